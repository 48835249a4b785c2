"""The drives of the thesis's robots as :class:`~bipedlab.models.drive_spec.DriveSpec` records.

The robot modules take their joints' limits from these records (``theta``'s knees,
``prototype17``'s joints), and the drive models of the method packages are built from the same
records (:class:`bipedlab.knee.KneeDrive`'s default is :data:`THETA_KNEE`), so a joint's limit and
its drive cannot disagree (tests/models/test_drive_limits.py). The thesis states neither robot's
motors; each record says what was chosen and why (docs/actuators.md, "One source of truth for a
drive's limits").
"""

from __future__ import annotations

from bipedlab.models.drive_spec import DriveSpec

THETA_KNEE = DriveSpec(
    name="theta knee: maxon RE 40 148867 24 V + 100:1 gear, 24 V bridge limited to 56 A",
    source=(
        "motor: maxon RE 40 148867 (24 V) as the bundled catalog's row (MGDB: k_t, R, rotor 134 g cm^2; i0 derived); "
        "gear: a 100:1 reduction of constant efficiency 0.72 (the catalog's 3-stage planetary figure), chosen so that "
        "the no-load speed is the spec's 8 rad/s; current limit: chosen so that the knee keeps the 120 N m the 47 kg "
        "walk asks of it (sec. 5.2 gives no drive data; the thesis's robot walked with its knees carrying the weight)"
    ),
    torque_constant_nm_a=0.0302,
    resistance_ohm=0.299,
    no_load_current_a=0.0935536,
    rotor_inertia_kgm2=1.34e-5,
    gear_ratio=100.0,
    gear_efficiency=0.72,
    bus_voltage_v=24.0,
    current_limit_a=56.0,
)

APP_A_JOINT = DriveSpec(
    name="App. A joint: maxon RE 30 310008 36 V + GP 32 C 111:1, LMD18200 bridge 36 V / 4 A",
    source=(
        "the bundled catalog's 'maxon RE 30 310008 36V' (k_t, R, L, rotor; i0 assumed) and 'maxon GP 32 C 111:1 (derived)' "
        "(ratio, efficiency; no input inertia given); the 36 V bus; current limit: the 'maximum H-bridge amplifier current of "
        "4 A' of the prototype's knee measurements (sec. 4.6.1, Fig. 4.11(b): 3 A walking, 'below' it), where App. A.2 "
        "gives the LMD18200's admissible load, 'up to 3 A at 55 V' (its continuous rating; its datasheet's peak is 6 A): "
        "the drive of bipedlab.joints.RigParams (docs/joints.md)"
    ),
    torque_constant_nm_a=0.0398,
    resistance_ohm=1.43,
    no_load_current_a=0.02,
    rotor_inertia_kgm2=3.31e-6,
    inductance_h=0.000281,
    gear_ratio=111.0,
    gear_efficiency=0.7,
    bus_voltage_v=36.0,
    current_limit_a=4.0,
)
