"""The ``--road-load-us`` / ``--road-load`` options that ``tractive range`` and ``tractive roadload
coastdown`` share: their help texts and the vehicle they give."""

from __future__ import annotations

ROAD_LOAD_US_HELP = (
    "Coastdown coefficients A,B,C in lbf, lbf/mph, lbf/mph² (the EPA Test Car List's target "
    "coefficients); they replace the vehicle's road load. Negative values: --road-load-us=-1,2,3."
)
ROAD_LOAD_SI_HELP = "Coastdown coefficients a,b,c in N, N/(m/s), N/(m/s)²; replace the road load."


def vehicle_with_road_load(vehicle: str | None, road_load_us: str | None,
                           road_load_si: str | None):
    """Load the vehicle and apply ``--road-load-us`` / ``--road-load`` (at most one)."""
    from ..errors import InputError
    from ..studies.roadload import SI_UNITS, US_UNITS, parse_coefficients
    from ..vehicle.files import load_vehicle

    car = load_vehicle(vehicle)
    if road_load_us is not None and road_load_si is not None:
        raise InputError("--road-load-us and --road-load: give at most one")
    if road_load_us is None and road_load_si is None:
        return car
    option, text, units = (("--road-load-us", road_load_us, US_UNITS) if road_load_us is not None
                           else ("--road-load", road_load_si, SI_UNITS))
    try:
        rl = parse_coefficients(text, option, units)
    except InputError as exc:  # a bound of the [road_load] table: name the option, not the class
        message = str(exc)
        if not message.startswith("RoadLoad: "):
            raise
        raise InputError(f"{option} {text!r}: {message.removeprefix('RoadLoad: ')} (in SI units: "
                         "a_n in N, b_n_per_mps in N/(m/s), c_n_per_mps2 in N/(m/s)²)") from None
    return car.with_updates({"road_load.a_n": rl.a_n, "road_load.b_n_per_mps": rl.b_n_per_mps,
                             "road_load.c_n_per_mps2": rl.c_n_per_mps2})
