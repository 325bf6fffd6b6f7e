"""The plant's vectors, declared once, in order: the state x, the inputs u, the signals y computed during a step and
the signals computed from them afterwards (kinematics), then the packed parameters p, a packed tyre and the
driver's parameters. Offsets and sizes come from the declarations (common.layout); compiled code reads the
returned offsets as integer constants.

The order of the recorded fields is the order of truth.csv's columns: the scalars as declared, then the per-wheel
fields wheel by wheel (fl, fr, rl, rr). Each recorded field says how it shows in the recording (entity path and
label; display units follow from its SI unit). The in-memory recording and the plant's journal hold every state.

A field's `signal` names the DBC signal(s) that carry it (plant_sim.wire derives the wire table from them).

Frames: the chassis position and ZYX Euler angles are in world axes, its velocity and angular velocity in body
axes; knuckle travel is along the body z-axis (up = compression). Wheels are ordered FL, FR, RL, RR everywhere.
Numba-free, so that configuration and its tests import no compiler.
"""
from __future__ import annotations

from common.layout import Layout, Schema, View

N_DELAY_MAX = 100                    # brake delay-line slots: covers 0.1 s at 1 kHz, 0.05 s at 2 kHz

PLANT = Schema("plant")
STATE = PLANT.layout("state")
INPUT = PLANT.layout("input")
OUTPUT = PLANT.layout("output")
KINEMATICS = PLANT.computed("kinematics")        # plant_sim.signals.kinematics: from x and y after a step

VEH, DRV, STEER, WHL = "plant/vehicle", "plant/driver", "plant/steering", "plant/wheels/{w}"

# --- the chassis ---------------------------------------------------------------------------------------------
X = STATE.add("x", "m", "chassis CG position, world x", record=True)
Y = STATE.add("y", "m", "chassis CG position, world y", record=True)
Z = STATE.add("z", "m", "chassis CG height, world z", record=True)
YAW = STATE.add("yaw", "rad", "ZYX Euler yaw", record=True, view=View(f"{VEH}/yaw", "yaw"))
PITCH = STATE.add("pitch", "rad", "ZYX Euler pitch", record=True, view=View(f"{VEH}/pitch", "pitch"))
ROLL = STATE.add("roll", "rad", "ZYX Euler roll", record=True, view=View(f"{VEH}/roll", "roll"))
U = STATE.add("vx_body", "m/s", "chassis CG velocity, body x", record=True)
V = STATE.add("vy_body", "m/s", "chassis CG velocity, body y", record=True)
W = STATE.add("vz_body", "m/s", "chassis CG velocity, body z", record=True)
P = STATE.add("roll_rate", "rad/s", "chassis angular velocity, body x", record=True,
              view=View(f"{VEH}/roll_rate", "roll rate"))
Q = STATE.add("pitch_rate", "rad/s", "chassis angular velocity, body y", record=True)
R = STATE.add("yaw_rate_body", "rad/s", "chassis angular velocity, body z", record=True)
KINEMATICS.add("yaw_rate", "rad/s", "rate of the Euler yaw", record=True, view=View(f"{VEH}/yaw_rate", "yaw rate, plant"))
KINEMATICS.add("speed", "m/s", "horizontal speed of the CG", record=True, view=View(f"{VEH}/speed", "speed"))
KINEMATICS.add("vx", "m/s", "CG velocity along the heading, horizontal", record=True,
               view=View(f"{VEH}/vx", "longitudinal speed", 1.0, "m/s"))
KINEMATICS.add("vy", "m/s", "CG velocity across the heading, horizontal", record=True,
               view=View(f"{VEH}/vy", "lateral speed", 1.0, "m/s"))
KINEMATICS.add("sideslip", "rad", "atan(vy/vx) at the CG (0 below 0.5 m/s)", record=True,
               view=View(f"{VEH}/sideslip", "sideslip, plant"))
KINEMATICS.add("ax", "m/s^2", "CG acceleration along the heading, horizontal", record=True,
               view=View(f"{VEH}/ax", "longitudinal acceleration"))
KINEMATICS.add("ay", "m/s^2", "CG acceleration across the heading, horizontal", record=True,
               view=View(f"{VEH}/ay", "lateral acceleration"))

# --- the driver ----------------------------------------------------------------------------------------------
U_HANDWHEEL = INPUT.add("handwheel", "rad", "handwheel angle", record=True, view=View(f"{DRV}/handwheel", "handwheel"))
U_DRIVE = INPUT.add("drive_torque", "N m", "total drive torque at the wheels", record=True,
                    view=View(f"{DRV}/drive_torque", "drive torque"))
U_PEDAL = INPUT.add("pedal_pressure", "Pa", "driver's master-cylinder pressure", record=True,
                    view=View(f"{DRV}/pedal_pressure", "pedal pressure"))

# --- actuators (plant_sim/actuators): AFS; the brakes are per wheel, below ------------------------------------
U_AFS_REQ = INPUT.add("afs_request", "rad", "superimposed road-wheel angle requested", record=True,
                      view=View(f"{STEER}/afs_request", "AFS angle, request received"), signal="ECU_AfsCmd.AfsAngleReq")
AFS = STATE.add("afs_angle", "rad", "superimposed road-wheel angle of the actuator", record=True,
                view=View(f"{STEER}/afs_angle", "AFS angle, actuator"))

# --- per wheel -----------------------------------------------------------------------------------------------
OMEGA = STATE.add("omega", "rad/s", "wheel spin", wheels=True, record=True)
KINEMATICS.add("wheel_speed", "m/s", "circumferential speed, omega r_D", wheels=True, record=True,
               view=View(f"{WHL}/speed", "wheel speed {w}"))
Y_DELTA = OUTPUT.add("steer", "rad", "road-wheel steer angle incl. AFS, roll and compliance steer", wheels=True,
                     record=True, view=View(f"{WHL}/steer", "steer {w}"))
Y_FZ = OUTPUT.add("fz", "N", "tyre vertical force", wheels=True, record=True, view=View(f"{WHL}/fz", "Fz {w}"))
Y_FX = OUTPUT.add("fx", "N", "tyre longitudinal force, tyre axes", wheels=True, record=True,
                  view=View(f"{WHL}/fx", "Fx {w}"))
Y_FY = OUTPUT.add("fy", "N", "tyre lateral force, tyre axes", wheels=True, record=True, view=View(f"{WHL}/fy", "Fy {w}"))
Y_SX = OUTPUT.add("slip_x", "-", "longitudinal slip", wheels=True, record=True,
                  view=View(f"{WHL}/slip_x", "longitudinal slip {w}"))
Y_SY = OUTPUT.add("slip_y", "-", "lateral slip", wheels=True, record=True, view=View(f"{WHL}/slip_y", "lateral slip {w}"))
Y_MU = OUTPUT.add("mu", "-", "road friction under the wheel", wheels=True, record=True)
U_PREQ = INPUT.add("brake_request", "Pa", "wheel-pressure target the ECU commands (while it controls the wheel)",
                   wheels=True, record=True, view=View(f"{WHL}/brake_request", "brake request received {w}"),
                   signal="ECU_BrakeCmd.PressReq_{W}")
U_PCTL = INPUT.add("brake_control", "-", "1 while the ECU controls the wheel's pressure (valves), 0: it follows the"
                   " master cylinder", wheels=True, record=True, signal="ECU_BrakeCmd.PressCtl_{W}")
PB = STATE.add("brake_pressure", "Pa", "wheel-brake pressure", wheels=True, record=True,
               view=View(f"{WHL}/brake_pressure", "brake pressure {w}"))
Y_TB = OUTPUT.add("brake_torque", "N m", "brake torque applied", wheels=True, record=True)
Y_DRIVE = OUTPUT.add("drive_torque", "N m", "drive torque per wheel", wheels=True, record=True)
ZK = STATE.add("susp_travel", "m", "knuckle travel along body z, up = compression", wheels=True, record=True,
               view=View(f"{WHL}/susp_travel", "suspension travel {w}", 1e3, "mm"))
Y_FSUSP = OUTPUT.add("susp_force", "N", "spring + damper + stops + anti-roll bar", wheels=True, record=True)
XE = STATE.add("tyre_defl_x", "m", "longitudinal tyre deflection", wheels=True, record=True)
YE = STATE.add("tyre_defl_y", "m", "lateral tyre deflection", wheels=True, record=True)

# --- not recorded --------------------------------------------------------------------------------------------
DZK = STATE.add("susp_rate", "m/s", "knuckle travel rate", wheels=True)
DELAY_HEAD = STATE.add("delay_head", "-", "newest slot of the brake transport-delay ring (the ring itself is an"
                                          " array of its own, N_DELAY_MAX x 4 requests in Pa, updated in place)")
Y_VDOT = OUTPUT.add("vdot", "m/s^2", "chassis dv/dt in body axes (not including omega x v)", n=3)
Y_WDOT = OUTPUT.add("wdot", "rad/s^2", "chassis angular acceleration, body axes", n=3)
Y_RD = OUTPUT.add("rd", "m", "dynamic rolling radius", wheels=True)

N_STATE, N_INPUT, N_OUT = STATE.size, INPUT.size, OUTPUT.size

# --- the sensor cluster's reading (plant_sim.sensors), as the plant sends it -----------------------------------
SEN = "plant/sensors"
SENSORS = Layout("sensors")
S_WHEEL_SPEED = SENSORS.add("wheel_speed", "m/s", "wheel circumferential speed at the nominal dynamic radius",
                            wheels=True, view=View(SEN + "/wheel_speed/{w}", "wheel speed sent {w}"),
                            signal="ESC_WheelSpeeds.WhlSpd_{W}")
S_YAW_RATE = SENSORS.add("yaw_rate", "rad/s", "yaw rate, body z", view=View(f"{SEN}/yaw_rate", "yaw rate sent"),
                         signal="ESC_Dynamics.YawRate")
S_LAT_ACCEL = SENSORS.add("lat_accel", "m/s^2", "specific force at the sensor, body y (gravity included)",
                          view=View(f"{SEN}/lat_accel", "lateral acceleration sent"), signal="ESC_Dynamics.LatAccel")
S_LONG_ACCEL = SENSORS.add("long_accel", "m/s^2", "specific force at the sensor, body x",
                           view=View(f"{SEN}/long_accel", "longitudinal acceleration sent"),
                           signal="ESC_Dynamics.LongAccel")
S_HANDWHEEL = SENSORS.add("handwheel", "rad", "handwheel angle", view=View(f"{SEN}/handwheel", "handwheel sent"),
                          signal="ESC_Driver.SteeringWheelAngle")
S_HANDWHEEL_RATE = SENSORS.add("handwheel_rate", "rad/s", "handwheel rate, from the last reading",
                               view=View(f"{SEN}/handwheel_rate", "handwheel rate sent"),
                               signal="ESC_Driver.SteeringWheelSpeed")
S_MASTER_PRESSURE = SENSORS.add("master_pressure", "Pa", "master-cylinder pressure",
                                view=View(f"{SEN}/master_pressure", "master pressure sent"),
                                signal="ESC_Driver.MasterCylPressure")
S_BRAKE_SWITCH = SENSORS.add("brake_switch", "-", "brake pedal switch: master pressure above BRAKE_SWITCH_PA",
                             signal="ESC_Driver.BrakePedalSwitch")
N_SENSORS = SENSORS.size
BRAKE_SWITCH_PA = 2e4

# --- packed vehicle parameters p (plant_sim.pack.pack_vehicle) -------------------------------------------------
PARAMS = Layout("params")
P_MC = PARAMS.add("sprung_mass", "kg", "chassis (sprung) mass")
P_MK = PARAMS.add("corner_mass", "kg", "knuckle + wheel mass per corner", wheels=True)
P_IC = PARAMS.add("chassis_inertia", "kg m^2", "chassis inertia about its CG: Ixx, Iyy, Izz", n=3)
P_G = PARAMS.add("g", "m/s^2", "gravity")
P_AX = PARAMS.add("wheel_x", "m", "design wheel-centre position in body axes, x", wheels=True)
P_AY = PARAMS.add("wheel_y", "m", "... y", wheels=True)
P_AZ = PARAMS.add("wheel_z", "m", "... z", wheels=True)
P_PRELOAD = PARAMS.add("preload", "N", "spring force at design travel", wheels=True)
P_KS = PARAMS.add("spring_rate", "N/m", wheels=True)
P_CBUMP = PARAMS.add("damper_bump", "N s/m", wheels=True)
P_CREB = PARAMS.add("damper_rebound", "N s/m", wheels=True)
P_KARB = PARAMS.add("antiroll", "N/m", "anti-roll bar as force per m of left-right travel difference", wheels=True)
P_HRC = PARAMS.add("roll_centre_height", "m", wheels=True)
P_CLEAR_BUMP = PARAMS.add("bump_clearance", "m", "bump-stop clearance", wheels=True)
P_CLEAR_REB = PARAMS.add("rebound_clearance", "m", "rebound-stop clearance", wheels=True)
P_KSTOP = PARAMS.add("stop_rate", "N/m", wheels=True)
P_ROLL_STEER = PARAMS.add("roll_steer", "-", "rad per rad of roll, sign applied: front -e, rear +e", wheels=True)
P_COMPLIANCE = PARAMS.add("compliance_steer", "rad/N", "rad per N of lateral force, sign applied", wheels=True)
P_DRIVE_SPLIT = PARAMS.add("drive_split", "-", "share of the total drive torque per wheel", wheels=True)
P_DRIVER_STEER = PARAMS.add("driver_steered", "-", "1 for the wheels the handwheel steers", wheels=True)
P_STEER_RATIO = PARAMS.add("steer_ratio", "-", "handwheel angle / road-wheel angle")
P_MAX_STEER = PARAMS.add("max_steer", "rad", "road-wheel angle limit of the driver's steering")
P_DRAG = PARAMS.add("drag", "kg/m", "0.5 rho c_d A")
P_MAX_DRIVE = PARAMS.add("max_drive", "N m", "total drive torque limit")
# actuators: AFS
P_AFS_WHEEL = PARAMS.add("afs_steered", "-", "1 for the wheels the AFS angle is superimposed on", wheels=True)
P_AFS_MAX = PARAMS.add("afs_max", "rad", "superimposed angle limit")
P_AFS_RATE = PARAMS.add("afs_rate", "rad/s", "superimposed angle rate limit")
P_AFS_TAU = PARAMS.add("afs_tau", "s", "actuator time constant")
# actuators: brakes
P_KBRAKE = PARAMS.add("brake_gain", "N m/Pa", "brake torque per wheel pressure", wheels=True)
P_PMAX = PARAMS.add("max_pressure", "Pa")
P_BRAKE_TAU = PARAMS.add("brake_tau", "s", "hydraulic time constant")
P_BRAKE_DELAY = PARAMS.add("brake_delay", "s", "transport delay")
P_BUILD_RATE = PARAMS.add("build_rate", "Pa/s")
P_RELEASE_RATE = PARAMS.add("release_rate", "Pa/s")

# --- a packed tyre (plant_sim.tyre_params.pack_tyre): per direction the five TMeasy curve parameters at the
# two load points F_z^N and 2 F_z^N, then the tyre's own constants ---------------------------------------------
CURVE = Layout("tyre curve")
DF0 = CURVE.add("initial_slope", "N", "dF^0 (N per unit slip) at F_z^N, 2 F_z^N", n=2)
FM = CURVE.add("max_force", "N", "F^M", n=2)
SM = CURVE.add("slip_at_max", "-", "s^M", n=2)
FS = CURVE.add("sliding_force", "N", "F^S", n=2)
SS = CURVE.add("slip_at_sliding", "-", "s^S", n=2)
TYRE = Layout("tyre")
T_X = TYRE.add("longitudinal", "-", "longitudinal curve block", n=CURVE.size)
T_Y = TYRE.add("lateral", "-", "lateral curve block", n=CURVE.size)
T_FZN = TYRE.add("nominal_load", "N", "F_z^N")
T_R0 = TYRE.add("unloaded_radius", "m")
T_CZ = TYRE.add("vertical_stiffness", "N/m")
T_DZ = TYRE.add("vertical_damping", "N s/m")
T_CX = TYRE.add("long_stiffness", "N/m", "deflection dynamics")
T_CY = TYRE.add("lat_stiffness", "N/m")
T_DX = TYRE.add("long_damping", "N s/m")
T_DY = TYRE.add("lat_damping", "N s/m")
T_RR = TYRE.add("rolling_resistance", "-")
T_VN = TYRE.add("slip_velocity_offset", "m/s", "v_N")
T_MUREF = TYRE.add("reference_friction", "-")
T_J = TYRE.add("spin_inertia", "kg m^2")
N_TYRE = TYRE.size
P_TYRE = PARAMS.add("tyres", "-", "one packed tyre per wheel", n=4 * N_TYRE)
N_PARAMS = PARAMS.size

# --- the driver's parameters (plant_sim.scenario.prepare) and state -------------------------------------------
STEER_TYPES = {"none": 0, "step": 1, "ramp": 2, "sine": 3, "sine_with_dwell": 4, "path": 5}
ST_NONE, ST_STEP, ST_RAMP, ST_SINE, ST_SINE_DWELL, ST_PATH = (STEER_TYPES[k] for k in STEER_TYPES)
DRIVER = Layout("driver")
D_STEER_TYPE = DRIVER.add("steer_type", "-", "a value of STEER_TYPES")
D_START = DRIVER.add("start", "s")
D_AMP = DRIVER.add("amplitude", "rad", "handwheel amplitude; its sign gives the first direction")
D_FREQ = DRIVER.add("frequency", "Hz")
D_RATE = DRIVER.add("rate", "rad/s", "handwheel rate of steps and ramps")
D_DWELL = DRIVER.add("dwell", "s")
D_CYCLES = DRIVER.add("cycles", "-", "sine periods")
D_HW_MAX = DRIVER.add("handwheel_max", "rad", "handwheel angle limit")
D_GAIN = DRIVER.add("gain", "1/s", "path follower: lateral-error gain of the Stanley law")
D_POINT = DRIVER.add("point_ahead", "m", "path follower: its reference point ahead of the CG")
D_STEER_LAG = DRIVER.add("steer_lag", "s", "first-order lag of the path follower's hands")
D_WHEELBASE = DRIVER.add("wheelbase", "m")
D_RATIO = DRIVER.add("ratio", "-", "steering ratio")
D_SPEED_MODE = DRIVER.add("speed_mode", "-", "0 coast, 1 hold the target speed until the release")
D_TARGET = DRIVER.add("target_speed", "m/s")
D_RELEASE = DRIVER.add("release", "s", "throttle released at this time")
D_KP = DRIVER.add("kp", "N s/m", "speed holder: N m per m/s")
D_KI = DRIVER.add("ki", "N/m", "speed holder: N m per m")
D_BRAKE_P = DRIVER.add("brake_pressure", "Pa", "pedal (master-cylinder) pressure")
D_BRAKE_START = DRIVER.add("brake_start", "s")
D_BRAKE_RATE = DRIVER.add("brake_rate", "Pa/s")
D_BRAKE_END = DRIVER.add("brake_end", "s", "released at this time")
D_HW_RATE_MAX = DRIVER.add("handwheel_rate_max", "rad/s", "the driver's fastest hand")
D_KUS = DRIVER.add("understeer_gradient", "-", "rad per m/s^2, as the driver has learnt it")
D_FF_PREVIEW = DRIVER.add("feedforward_preview", "s", "the curvature feed-forward looks this far ahead")
N_DRIVER = DRIVER.size
DRIVER_STATE = Layout("driver state")
DS_SPEED_INT = DRIVER_STATE.add("speed_integral", "m", "speed-error integral")
DS_HW = DRIVER_STATE.add("handwheel", "rad", "handwheel angle held by the path follower")
N_DRIVER_STATE = DRIVER_STATE.size
