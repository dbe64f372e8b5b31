"""The merge's statistics: the disagreement test, what each number in the spec is called,
the merge methods, one-source DOFs, and the loader of the old ``ci95`` key."""
from __future__ import annotations

import warnings

import numpy as np
import pytest

from auvmodel.parsers.errors import ConventionError, DisagreementWarning
from auvmodel.pipeline.core import spec as specs
from auvmodel.pipeline.damping.heterogeneity import Z95, disagreement
from auvmodel.pipeline.damping.merge import SourceSummary, merge_sources
from auvmodel.pipeline.stages import damping_merge


def fit(name, lin, quad, rel=0.03):
    """A fitted source with 95 % intervals of ±rel on both coefficients."""
    return SourceSummary(name, lin, quad, speed_range=(0.0, 1.0),
                         ci95=((lin * (1 - rel), lin * (1 + rel)),
                               (quad * (1 - rel), quad * (1 + rel))))


FAMILY = [fit("rov-a", 2.0, 20.0), fit("rov-b", 2.1, 21.0), fit("rov-c", 1.9, 19.5),
          fit("rov-d", 2.05, 20.5), fit("rov-e", 6.0, 60.0)]          # e: 3x the others


def test_one_source_three_times_the_others_is_flagged_and_named():
    d = disagreement(FAMILY)
    assert d.flagged is True and d.outlier == "rov-e"
    assert d.birge_ratio > 5 and d.p_value < 1e-6
    assert d.birge_without_outlier < 1.5          # the other four agree
    assert "rov-e" in d.note


def test_two_sources_that_agree_within_their_intervals_are_not_flagged():
    d = disagreement([fit("a", 2.0, 20.0), fit("b", 2.04, 20.3)])
    assert d.flagged is False and d.outlier is None
    assert d.birge_ratio < 1.0 and "agree" in d.note


def test_two_sources_that_disagree_name_no_outlier():
    d = disagreement([fit("a", 2.0, 20.0), fit("b", 6.0, 60.0)])
    assert d.flagged is True and d.outlier is None
    assert "cannot be told" in d.note


def test_cochrans_q_by_hand():
    # two speeds of the common range; at the top speed every force is L + Q
    d = disagreement([fit("a", 2.0, 20.0, 0.0), fit("b", 2.0, 22.0, 0.0)], floor_percent=5)
    f = np.array([22.0, 24.0])
    s = 0.05 * f / Z95
    w = 1 / s ** 2
    q = np.sum(w * (f - np.sum(w * f) / w.sum()) ** 2)
    assert d.speed == pytest.approx(1.0) and d.q == pytest.approx(q)
    assert d.birge_ratio == pytest.approx(np.sqrt(q))


def test_one_source_spread_not_measured():
    d = disagreement([fit("only", 2.0, 20.0)])
    assert d.flagged is None and d.note == "one source: spread not measured"


def _spec(sources):
    spec = specs.new_spec("t", rho=1000.0)
    for name, block in sources.items():
        spec = specs.put_damping_source(spec, "surge", name, block, "fit-damping")
    return spec


def _block(lin, quad, ci=None):
    return {"symmetric": {"linear": lin, "quadratic": quad, "half_difference": [0.0, 0.0],
                          "speed_range": [0.0, 1.0],
                          "ci95": ci or {"linear": None, "quadratic": None}}, "rho": None}


@pytest.fixture
def mixed_margin():
    """A fitted source with intervals and a published fit without: the merged margin."""
    spec = _spec({"cfd": _block(2.0, 20.0, {"linear": [1.9, 2.1], "quadratic": [19.0, 21.0]}),
                  "published": _block(2.2, 21.0)})
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DisagreementWarning)
        damping_merge.remerge(spec, "surge")
    return spec["damping"]["surge"]["margin"]


def test_label_interval_is_the_span_of_the_sources(mixed_margin):
    q = mixed_margin["quadratic"]
    assert q["interval"] == [20.0, 21.0] and "span of the sources" in q["interval_is"]
    assert "ci95" not in q                                  # the old, misnamed key is gone


def test_label_nominal_ci95_only_from_data(mixed_margin):
    # a published fit has no interval from data: no 95 % interval of the nominal, and why
    q = mixed_margin["quadratic"]
    assert q["nominal_ci95"] is None and "published" in q["nominal_ci95_is"]


def test_label_source_ci95_names_each_sources_own_interval(mixed_margin):
    assert mixed_margin["quadratic"]["source_ci95"] == {"cfd": [19.0, 21.0]}
    assert mixed_margin["linear"]["source_ci95"] == {"cfd": [1.9, 2.1]}


def test_label_disagreement_names_its_statistic(mixed_margin):
    d = mixed_margin["disagreement"]
    assert d["statistic"].startswith("Cochran's Q") and d["floor_percent"] == 5.0
    assert d["birge_ratio"] == pytest.approx(np.sqrt(d["q"] / d["degrees_of_freedom"]))


def test_label_method_names_the_merge(mixed_margin):
    assert mixed_margin["method_name"] == "weighted"
    assert "weighted mean" in mixed_margin["method"]


def test_the_nominal_interval_is_the_weighted_means_from_the_standard_errors():
    spec = _spec({"a": _block(2.0, 20.0, {"linear": [1.9, 2.1], "quadratic": [19.0, 21.0]}),
                  "b": _block(2.0, 20.5, {"linear": [1.8, 2.2], "quadratic": [20.0, 21.0]})})
    damping_merge.remerge(spec, "surge")
    q = spec["damping"]["surge"]["margin"]["quadratic"]
    se = np.array([1.0, 0.5]) / Z95
    half = Z95 * np.sqrt(np.sum((0.5 * se) ** 2))
    assert q["nominal_ci95"] == pytest.approx([20.25 - half, 20.25 + half])
    assert "standard errors" in q["nominal_ci95_is"]


def test_one_source_dof_reports_no_spread():
    spec = _spec({"only": _block(2.0, 20.0)})
    damping_merge.remerge(spec, "surge")
    m = spec["damping"]["surge"]["margin"]
    assert m["spread"] == "one source: spread not measured"
    assert m["linear"]["percent"] is None and m["quadratic"]["percent"] is None
    assert m["disagreement"]["note"] == "one source: spread not measured"


def test_merge_methods():
    srcs = [fit("a", 1.0, 10.0), fit("b", 2.0, 20.0), fit("c", 6.0, 60.0)]
    assert merge_sources(srcs).nominal == pytest.approx((3.0, 30.0))         # weighted (=mean)
    assert merge_sources(srcs, method="median").nominal == pytest.approx((2.0, 20.0))
    heavy = [SourceSummary("a", 1.0, 10.0, weight=3.0), SourceSummary("b", 5.0, 30.0)]
    assert merge_sources(heavy).nominal == pytest.approx((2.0, 15.0))
    assert merge_sources(heavy, method="mean").nominal == pytest.approx((3.0, 20.0))
    iv = merge_sources(srcs, method="inverse-variance")
    # disagreeing sources: tau^2 > 0 makes the random-effects weights nearly equal
    assert 2.0 < iv.nominal[1] < 30.0 and "DerSimonian" in iv.nominal_ci95_basis[1]
    with pytest.raises(ConventionError, match="standard error"):
        merge_sources([SourceSummary("pub", 1.0, 10.0), fit("b", 2.0, 20.0)],
                      method="inverse-variance")


def test_the_papers_weighted_mean_stays_the_default():
    m = merge_sources([SourceSummary("pool", 10.75, 21.4, speed_range=(0, 0.5)),
                       SourceSummary("cfx", 0.0089, 28.6, speed_range=(0, 0.5))])
    assert m.method == "weighted" and m.nominal == pytest.approx((5.37945, 25.0))


def test_a_disagreement_warns_once_per_merge():
    spec = _spec({"a": _block(2.0, 20.0), "b": _block(6.0, 60.0)})
    with pytest.warns(DisagreementWarning, match="disagree"):
        damping_merge.remerge(spec, "surge")


def test_an_old_specs_ci95_is_read_under_the_name_of_what_it_was(tmp_path):
    spec = _spec({"a": _block(2.0, 20.0), "b": _block(2.1, 20.5)})
    damping_merge.remerge(spec, "surge")
    for term in ("linear", "quadratic"):
        m = spec["damping"]["surge"]["margin"][term]
        for k in ("nominal_ci95", "nominal_ci95_is", "source_ci95", "interval_is"):
            del m[k]
        m["ci95"] = [1.0, 2.0]
    loaded = specs.loads(specs.dump(spec))
    assert loaded == specs.loads(specs.dump(loaded))          # the file is read as it is
    from auvmodel.pipeline.damping.merge import term_statistics
    m = term_statistics(loaded["damping"]["surge"]["margin"]["quadratic"])
    assert m["union_of_source_intervals"] == [1.0, 2.0] and "ci95" not in m
    assert m["nominal_ci95"] is None and "before" in m["nominal_ci95_is"]
