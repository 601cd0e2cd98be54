"""The engine's records: one vehicle's parameters (:data:`VEHICLE`), and the names and order of
the summary fields and series rows the loop writes (:mod:`tractive.engine.kernels.loop`).

Plain numpy, no compiled code: the Python side packs vehicles into :data:`VEHICLE` rows
(:mod:`tractive.engine.packing`) and reads the loop's output by these names.
"""

from __future__ import annotations

import numpy as np

# --- the vehicle record: the engine's parameters of one vehicle, SI -------------------------
VEHICLE = np.dtype([
    ("mass_kg", "f8"), ("gravity_mps2", "f8"),
    ("rolling_force_n", "f8"),            # μ_rr·m·g (without a road-load section)
    ("aero_n_per_mps2", "f8"),            # ½·ρ·C_D·A
    ("wind_speed_mps", "f8"),
    ("has_road_load", "f8"), ("road_load_a_n", "f8"), ("road_load_b_n_per_mps", "f8"),
    ("road_load_c_n_per_mps2", "f8"),
    ("equivalent_mass_kg", "f8"),         # m_eq
    ("rotating_mass_kg", "f8"),           # m_eq − m: every rotating inertia, at the road
    ("driven_rotating_mass_kg", "f8"),    # m_drv: what the motor accelerates directly
    ("wheel_radius_m", "f8"), ("gear_ratio", "f8"), ("gear_efficiency", "f8"),
    ("peak_torque_nm", "f8"), ("peak_power_w", "f8"), ("max_speed_radps", "f8"),
    ("loss_kc", "f8"), ("loss_ki", "f8"), ("loss_kw", "f8"), ("loss_c0", "f8"),
    ("has_map", "f8"), ("has_generating_map", "f8"), ("map_speeds", "i8"), ("map_torques", "i8"),
    ("max_discharge_power_w", "f8"), ("max_charge_power_w", "f8"),
    ("regen_share", "f8"), ("fade_full_speed_mps", "f8"), ("fade_zero_speed_mps", "f8"),
    ("aux_power_w", "f8"),
    ("soc_start", "f8"), ("soc_min", "f8"), ("soc_max", "f8"),
    ("resistance_ohm", "f8"), ("capacity_c", "f8"), ("nominal_voltage_v", "f8"),
    ("has_ocv", "f8"), ("ocv_points", "i8"),
    ("charger_efficiency", "f8"),
    ("friction_coefficient", "f8"), ("cg_height_over_wheelbase", "f8"),
    ("driven_static_fraction", "f8"), ("transfer_sign", "f8"),
    # the weather (tractive.physics.climate): 0/1 switches, then the cabin and the pack
    ("thermal_on", "f8"), ("hvac_on", "f8"), ("battery_thermal_on", "f8"),
    ("ambient_c", "f8"), ("cabin_initial_c", "f8"), ("cabin_setpoint_c", "f8"),
    ("cabin_conductance_w_per_k", "f8"), ("cabin_gains_w", "f8"),
    ("cabin_capacity_j_per_k", "f8"), ("hvac_cop_heating", "f8"), ("hvac_cop_cooling", "f8"),
    ("hvac_heat_max_w", "f8"), ("hvac_cool_max_w", "f8"), ("hvac_blower_w", "f8"),
    ("battery_initial_c", "f8"), ("battery_reference_c", "f8"),
    ("battery_er_over_r_k", "f8"), ("battery_eq_over_r_k", "f8"),
    ("battery_capacity_j_per_k", "f8"), ("battery_conductance_w_per_k", "f8"),
    ("battery_heater_w", "f8"), ("battery_heater_setpoint_c", "f8"),
    ("charge_zero_c", "f8"), ("charge_full_c", "f8"), ("charge_rate_w", "f8"),
    ("hot_derate_c", "f8"), ("hot_max_c", "f8"),
], align=True)

# --- what bound a step (series column "limited_by") -----------------------------------------
LIM_NONE, LIM_MOTOR, LIM_BATTERY, LIM_TRACTION, LIM_BRAKE_TRACTION = 0, 1, 2, 3, 4

#: The engine's summary of one vehicle: these fields, in this order.
SUMMARY_FIELDS = (
    "distance_m", "energy_wheel_positive_j", "energy_wheel_negative_j", "energy_battery_j",
    "energy_grid_j", "regen_recovered_j", "energy_wheel_net_j", "energy_rolling_j",
    "energy_aero_j", "energy_grade_j", "energy_inertia_j", "loss_gear_j", "loss_motor_j",
    "loss_battery_j", "loss_brakes_j", "energy_aux_j", "soc_end", "battery_depleted",
    "limited_steps", "limited_time_s", "max_force_shortfall_n", "max_power_shortfall_w",
    "max_motor_power_shortfall_w", "max_battery_power_shortfall_w", "stalled_time_s",
    "limited_by_motor_steps", "limited_by_battery_steps", "limited_by_traction_steps",
    "limited_by_brake_traction_steps", "regen_refused_soc_j", "energy_aux_unserved_j",
    "max_speed_error_mps", "energy_hvac_j", "energy_battery_heater_j", "energy_hvac_unserved_j",
    "temperature_cabin_end_c", "temperature_battery_end_c",
)
N_SUMMARY = len(SUMMARY_FIELDS)
SUMMARY_INDEX = {name: i for i, name in enumerate(SUMMARY_FIELDS)}

#: Per-sample series (row j + 1 is the sample that ends step j; row 0 the start).
SERIES_ROWS = (
    "speed_mps", "distance_m", "grade", "acceleration_mps2", "force_rolling_n", "force_grade_n",
    "force_aero_n", "force_inertia_n", "force_total_n", "power_wheel_w", "motor_speed_rpm",
    "motor_torque_nm", "motor_max_torque_nm", "power_motor_shaft_w", "power_motor_electrical_w",
    "loss_gear_w", "loss_motor_w", "power_friction_brake_w", "power_aux_w",
    "power_battery_terminal_w", "loss_battery_w", "power_battery_chemical_w",
    "battery_current_a", "battery_ocv_v", "battery_voltage_v", "soc", "force_demand_n",
    "force_drive_limit_n", "force_brake_limit_n", "force_traction_limit_n",
    "normal_load_driven_n", "battery_power_limit_w", "battery_charge_limit_w", "limited_by",
    "moving_fraction", "trace_miss", "force_shortfall_n", "power_hvac_w",
    "power_battery_heater_w", "temperature_cabin_c", "temperature_battery_c",
)
N_SERIES = len(SERIES_ROWS)
SERIES_INDEX = {name: i for i, name in enumerate(SERIES_ROWS)}
