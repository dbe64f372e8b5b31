"""XML helpers shared by the simulator exporters (SDF, URDF/xacro): one element with its
text, and a vector as the space-separated numbers SDF and URDF attributes expect."""
from __future__ import annotations

import xml.etree.ElementTree as ET

import numpy as np

from auvmodel.pipeline.exports.common import fmt


def sub(parent: ET.Element, tag: str, text: str | None = None, **attrib) -> ET.Element:
    """A child element ``tag`` of ``parent`` with optional text and attributes."""
    e = ET.SubElement(parent, tag, attrib)
    if text is not None:
        e.text = text
    return e


def numbers(a) -> str:
    """Numbers as one space-separated text, each in the exports' 12-digit form."""
    return " ".join(fmt(v) for v in np.asarray(a, float).ravel())
