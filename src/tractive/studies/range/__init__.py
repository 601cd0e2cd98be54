r"""Range: how far a vehicle goes on its usable battery energy, the way labels compute it.

Three methods, each an orchestration of :func:`tractive.simulate` returning a result object with
``.summary``, ``.to_dataframe()`` and ``.plot()``:

- **EPA two-cycle** (:func:`epa_range`): the unadjusted city (UDDS) and highway (HWFET)
  consumptions and ranges, each adjusted to the label with EPA's derived 5-cycle factor for
  battery-electric vehicles, k = 0.7 (the value a manufacturer may use instead of running the
  five-cycle tests: it stands for what the two gentle dyno cycles leave out — higher speeds and
  accelerations, cold and hot weather, climate control). The factor *multiplies* the unadjusted
  fuel economy (MPGe, distance per energy) and range, so it *divides* the consumption per
  distance. City and highway are then combined 55 % / 45 %, in two different ways:

  - fuel economy and consumption: the combined fuel economy is the 0.55/0.45 *harmonic* mean of
    the city and highway fuel economies (40 CFR 600.206-12(a)(3)(i), 600.210-12), i.e. the
    arithmetic 0.55/0.45 mean of the consumptions per distance,

    .. math:: c_{comb} = 0.55\,c_{city} + 0.45\,c_{hwy},\qquad c_{label} = c_{comb}/0.7

  - driving range: the label's range is the 0.55/0.45 *arithmetic* mean of the adjusted city and
    highway *ranges* (each the usable energy over that cycle's battery consumption, SAE J1634
    §8 as 40 CFR 600.116-12(a) and 600.311-12 require),

    .. math:: R_{label} = 0.55\cdot 0.7\,\frac{E_{usable}}{c_{city,battery}}
                        + 0.45\cdot 0.7\,\frac{E_{usable}}{c_{hwy,battery}}

    which is never shorter than 0.7·E_usable/c_comb (the arithmetic mean of ranges is at least
    their harmonic mean). The text of 40 CFR 600.311-12(j) itself could not be retrieved for this
    release; the range rule follows the secondary sources (docs/range-and-road-load.md quotes
    them), the fuel-economy rule the regulation's own text.
- **WLTP** (:func:`wltp_range`): the consumption on WLTC class 3b (UNECE GTR 15) and
  R = E_usable / c_battery; no label factor.
- **Cruise** (:func:`cruise_range`): the range at steady speeds in the vehicle's weather, and
  the speed that goes furthest (the drag against the hourly loads: auxiliaries, climate control).
- **Repeat** (:func:`repeat_range`): the cycle driven again and again until the battery's usable
  SOC window is spent, with the OCV curve and the internal resistance evaluated at the SOC of each
  step (lower voltage, higher current and higher I²R losses towards the end), and the SOC trace.

A car that cannot drive the cycle at all (it covers less than 1 % of it: a grade beyond its
tyres' grip, a motor too weak to move it) has no consumption and no range: every method refuses
it with :class:`CannotDriveError` (:mod:`.drivable`).

Ranges use the battery's (chemical, DC) consumption, as EPA's multi-cycle test does (SAE J1634):
the usable energy is what the battery gives (with the battery's temperature model on, that of
the window the pack's starting temperature leaves, :func:`usable_energy_at_start_j`); the
consumption from the grid (charger losses included, what the label's kWh/100 mi shows) is
reported next to it. Every single-cycle range
satisfies consumption × range = usable energy exactly; the EPA combined range is the weighted
mean of two such ranges.
"""

from __future__ import annotations

from .cruise import (
    CRUISE_SPEEDS_KMH,
    CruiseRangeResult,
    cruise_range,
)
from .drivable import (
    MIN_DRIVEN_SHARE,
    CannotDriveError,
    check_drives,
    drive_shortfall,
    drives,
)
from .label import (
    EPA_CITY_WEIGHT,
    EPA_HIGHWAY_WEIGHT,
    EPA_LABEL_FACTOR,
    KWH_PER_GALLON_EQUIVALENT,
    RangeResult,
    check_vehicle_for_cycle,
    combined_fuel_economy,
    combined_range,
    cycle_range,
    epa_range,
    usable_energy_at_start_j,
    wltp_range,
)
from .methods import (
    range_summary,
    vehicle_range,
)
from .repeat import (
    MAX_REPEATS,
    RepeatRangeResult,
    repeat_range,
)
from .weather import (
    AMBIENT_STUDY_TEMPERATURES_C,
    AmbientRangeResult,
    ambient_range,
)

__all__ = [
    "AMBIENT_STUDY_TEMPERATURES_C",
    "CRUISE_SPEEDS_KMH",
    "EPA_CITY_WEIGHT",
    "EPA_HIGHWAY_WEIGHT",
    "EPA_LABEL_FACTOR",
    "KWH_PER_GALLON_EQUIVALENT",
    "MAX_REPEATS",
    "MIN_DRIVEN_SHARE",
    "AmbientRangeResult",
    "CannotDriveError",
    "CruiseRangeResult",
    "RangeResult",
    "RepeatRangeResult",
    "ambient_range",
    "check_drives",
    "check_vehicle_for_cycle",
    "combined_fuel_economy",
    "combined_range",
    "cruise_range",
    "cycle_range",
    "drive_shortfall",
    "drives",
    "epa_range",
    "range_summary",
    "repeat_range",
    "usable_energy_at_start_j",
    "vehicle_range",
    "wltp_range",
]
