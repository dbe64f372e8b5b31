"""File formats → typed, SI-unit records.  Knows nothing about fitting."""
from .errors import (AuvModelError, ConventionError, ConvergenceError, FitError,  # noqa: F401
                     FormatDetectionError, ParseError, SpecError, UnitError)
