"""The plant's equations of motion: nine rigid bodies, suspension, steering, tyres, brakes. Compiled with numba.

Bodies and joints
    The chassis is a free rigid body (6 DOF). Each knuckle slides along the chassis z-axis (1 DOF: suspension
    travel) and carries its wheel, which spins about the knuckle's axle (1 DOF). Knuckles are point masses that
    rotate with the chassis; the equations for the 10 coupled DOF (chassis 6 + knuckles 4) follow from Kane's
    method with the exact mass matrix, solved by Cholesky every evaluation. Wheel spin is a separate 1-DOF
    equation per wheel (the wheels' gyroscopic moments on the chassis are neglected).
Suspension
    Spring with preload (static equilibrium at design travel), bump/rebound dampers, bump and rebound stops, an
    anti-roll bar per axle, and jacking forces from the roll-centre height (lateral tyre force times
    h_rc / half-track between knuckle and chassis, so that the lateral load transfer splits into its geometric and
    elastic parts). Roll steer (from suspension roll) and lateral-force compliance steer per axle.
Tyres
    TMeasy (see tmeasy.py) at the contact point straight below the wheel centre on a flat road, with Rill's
    first-order deflection dynamics in both directions; vertical force from the tyre's radial stiffness and
    damping, zero when the wheel lifts off.
`evaluate` is the pure derivative: it reads the state, inputs and parameters and writes the generalised
accelerations and the per-step coefficients that the integrator (integrator.py) needs into a workspace.
"""
from __future__ import annotations

import math

from common.jit import njit
from common.layout import Layout

from . import actuators
from . import layout as L
from .layout import N_TYRE, T_CX, T_CY, T_CZ, T_DX, T_DY, T_DZ, T_R0, T_RR, T_VN
from .tmeasy import combined

# workspace of one evaluation: what the integrator reads, and the sums the parts add into
WORKSPACE = Layout("workspace")
WS_ACC = WORKSPACE.add("acc", "-", "generalised accelerations: v_dot (3), w_dot (3), zeta_dot (4)", n=10)
WS_M = WORKSPACE.add("mass_matrix", "-", "10 x 10, row-major", n=100)
WS_RHS = WORKSPACE.add("rhs", "-", "right-hand side", n=10)
WS_TAU = WORKSPACE.add("wheel_torque", "N m", "wheel torque without the brake", wheels=True)
WS_TBCAP = WORKSPACE.add("brake_capacity", "N m", "brake torque available", wheels=True)
WS_XA = WORKSPACE.add("defl_x_a", "1/s", "deflection dynamics x_e' = -a x_e + b: a", wheels=True)
WS_XB = WORKSPACE.add("defl_x_b", "m/s", "... b", wheels=True)
WS_YA = WORKSPACE.add("defl_y_a", "1/s", wheels=True)
WS_YB = WORKSPACE.add("defl_y_b", "m/s", wheels=True)
WS_RD = WORKSPACE.add("rd", "m", "dynamic radius", wheels=True)
WS_ROT = WORKSPACE.add("rotation", "-", "rotation matrix body -> world, row-major", n=9)
WS_FORCE = WORKSPACE.add("force", "N", "external force on the system, body axes", n=3)
WS_MOMENT = WORKSPACE.add("moment", "N m", "external moment about the chassis CG, body axes", n=3)
WS_TBIAS = WORKSPACE.add("translational_bias", "N", "sum of the knuckles' m_k b_k", n=3)
WS_RBIAS = WORKSPACE.add("rotational_bias", "N m", "-(omega x I omega) - sum rho x m_k b_k", n=3)
WS_OMV = WORKSPACE.add("omega_x_v", "m/s^2", "chassis omega x v", n=3)
WS_MTOT = WORKSPACE.add("total_mass", "kg")
N_WS = WORKSPACE.size

SPIN_EPS = 0.1      # m/s: rolling-resistance torque fades to zero below this circumferential speed


@njit(cache=True)
def rotation(yaw, pitch, roll, R):
    """R = Rz(yaw) Ry(pitch) Rx(roll): body axes to world axes (R[i, j] as R[3 i + j])."""
    cy, sy = math.cos(yaw), math.sin(yaw)
    cp, sp = math.cos(pitch), math.sin(pitch)
    cr, sr = math.cos(roll), math.sin(roll)
    R[0] = cy * cp
    R[1] = cy * sp * sr - sy * cr
    R[2] = cy * sp * cr + sy * sr
    R[3] = sy * cp
    R[4] = sy * sp * sr + cy * cr
    R[5] = sy * sp * cr - cy * sr
    R[6] = -sp
    R[7] = cp * sr
    R[8] = cp * cr


@njit(cache=True)
def road_mu(road, x, y):
    """Friction at a world point: road[0] is the default, then patches (x0, x1, y0, y1, mu); the last wins."""
    mu = road[0]
    n = (road.shape[0] - 1) // 5
    for k in range(n):
        b = 1 + 5 * k
        if road[b] <= x < road[b + 1] and road[b + 2] <= y < road[b + 3]:
            mu = road[b + 4]
    return mu


@njit(cache=True)
def steer_angles(x, u, p, out):
    """Road-wheel angles: the driver's through the ratio where the handwheel steers, the steering actuators'
    angles (actuators.steer), roll and compliance steer."""
    d = u[L.U_HANDWHEEL] / p[L.P_STEER_RATIO]
    lim = p[L.P_MAX_STEER]
    d = min(max(d, -lim), lim)
    for a in range(2):
        left, right = 2 * a, 2 * a + 1
        t = p[L.P_AY + left] - p[L.P_AY + right]
        roll_susp = (x[L.ZK + right] - x[L.ZK + left]) / t
        for i in (left, right):
            tp = L.P_TYRE + i * N_TYRE
            fy_spring = p[tp + T_CY] * x[L.YE + i]
            delta = p[L.P_ROLL_STEER + i] * roll_susp + p[L.P_COMPLIANCE + i] * fy_spring
            steered, angle = actuators.steer(x, p, i)
            if p[L.P_DRIVER_STEER + i] > 0.5:
                delta += d + angle
            elif steered:
                delta += angle
            out[i] = delta


@njit(cache=True)
def suspension_force(x, p, i):
    """Force of the spring, damper, stops and anti-roll bar pushing chassis up and knuckle down, N."""
    z, zd = x[L.ZK + i], x[L.DZK + i]
    f = p[L.P_PRELOAD + i] + p[L.P_KS + i] * z
    f += (p[L.P_CBUMP + i] if zd > 0.0 else p[L.P_CREB + i]) * zd
    cb, cr = p[L.P_CLEAR_BUMP + i], p[L.P_CLEAR_REB + i]
    if z > cb:
        f += p[L.P_KSTOP + i] * (z - cb)
    elif z < -cr:
        f += p[L.P_KSTOP + i] * (z + cr)
    other = i + 1 if i % 2 == 0 else i - 1            # the same axle's other wheel (common.wheels order)
    f += p[L.P_KARB + i] * (z - x[L.ZK + other])
    return f


@njit(cache=True)
def cholesky_solve(M, b, n, out):
    """Solve M out = b for symmetric positive definite M (row-major, overwritten by its factor)."""
    for j in range(n):
        s = M[j * n + j]
        for k in range(j):
            s -= M[j * n + k] * M[j * n + k]
        d = math.sqrt(s)
        M[j * n + j] = d
        for i in range(j + 1, n):
            s = M[i * n + j]
            for k in range(j):
                s -= M[i * n + k] * M[j * n + k]
            M[i * n + j] = s / d
    for i in range(n):
        s = b[i]
        for k in range(i):
            s -= M[i * n + k] * out[k]
        out[i] = s / M[i * n + i]
    for i in range(n - 1, -1, -1):
        s = out[i]
        for k in range(i + 1, n):
            s -= M[k * n + i] * out[k]
        out[i] = s / M[i * n + i]


@njit(cache=True)
def evaluate(x, u, p, road, ws, y):
    """Generalised accelerations and per-step tyre/wheel coefficients at state x with inputs u: the chassis, then
    per corner its knuckle, tyre, suspension and wheel spin, then the coupled equations solved."""
    R = ws[WS_ROT:WS_ROT + 9]
    rotation(x[L.YAW], x[L.PITCH], x[L.ROLL], R)
    g = p[L.P_G]
    gbx, gby, gbz = -g * R[6], -g * R[7], -g * R[8]     # gravity in body axes
    steer = y[L.Y_DELTA:L.Y_DELTA + 4]
    steer_angles(x, u, p, steer)
    chassis_start(x, p, gbx, gby, gbz, ws)
    for i in range(4):
        rhx, rhy, rhz, kvx, kvy, kvz, biz = knuckle(x, p, i, gbx, gby, gbz, ws)
        tp = p[L.P_TYRE + i * N_TYRE:L.P_TYRE + (i + 1) * N_TYRE]
        fby, fbz, ftx, fz, rd = tyre(x, p, road, i, tp, rhx, rhy, rhz, kvx, kvy, kvz, steer[i], ws, y)
        # slider generalised force: tyre and gravity along e3, minus suspension and jacking
        fs = suspension_force(x, p, i)
        jack = -fby * p[L.P_HRC + i] / p[L.P_AY + i]
        mk = p[L.P_MK + i]
        ws[WS_RHS + 6 + i] = fbz + mk * gbz - fs - jack - mk * biz
        wheel_spin(x, u, p, i, tp, ftx, fz, rd, ws, y)
        y[L.Y_FSUSP + i] = fs
    chassis_solve(p, ws, y)


@njit(cache=True)
def chassis_start(x, p, gbx, gby, gbz, ws):
    """The chassis's own terms: its gravity and drag, its inertial bias, and its block of the mass matrix."""
    vx, vy, vz = x[L.U], x[L.V], x[L.W]
    wx, wy, wz = x[L.P], x[L.Q], x[L.R]
    mc = p[L.P_MC]
    ws[WS_FORCE] = mc * gbx - p[L.P_DRAG] * vx * abs(vx)
    ws[WS_FORCE + 1] = mc * gby
    ws[WS_FORCE + 2] = mc * gbz
    for k in range(3):
        ws[WS_MOMENT + k] = 0.0
        ws[WS_TBIAS + k] = 0.0
    ws[WS_OMV], ws[WS_OMV + 1], ws[WS_OMV + 2] = wy * vz - wz * vy, wz * vx - wx * vz, wx * vy - wy * vx
    Ixx, Iyy, Izz = p[L.P_IC], p[L.P_IC + 1], p[L.P_IC + 2]
    ws[WS_RBIAS] = -(wy * Izz * wz - wz * Iyy * wy)                 # -(omega x I omega)
    ws[WS_RBIAS + 1] = -(wz * Ixx * wx - wx * Izz * wz)
    ws[WS_RBIAS + 2] = -(wx * Iyy * wy - wy * Ixx * wx)
    M = ws[WS_M:WS_M + 100]
    for k in range(100):
        M[k] = 0.0
    ws[WS_MTOT] = mc
    # rotational inertia block starts with the chassis
    M[33] = Ixx
    M[44] = Iyy
    M[55] = Izz


@njit(cache=True)
def knuckle(x, p, i, gbx, gby, gbz, ws):
    """Knuckle i, a point mass sliding along the body z-axis: its mass-matrix entries, inertial bias and gravity.
    Returns its position rho and velocity (body axes) and its bias acceleration along e3."""
    vx, vy, vz = x[L.U], x[L.V], x[L.W]
    wx, wy, wz = x[L.P], x[L.Q], x[L.R]
    bx_c, by_c, bz_c = ws[WS_OMV], ws[WS_OMV + 1], ws[WS_OMV + 2]
    M = ws[WS_M:WS_M + 100]
    mk = p[L.P_MK + i]
    ws[WS_MTOT] += mk
    zi, zeta = x[L.ZK + i], x[L.DZK + i]
    rhx, rhy, rhz = p[L.P_AX + i], p[L.P_AY + i], p[L.P_AZ + i] + zi
    # knuckle velocity in body axes: v + w x rho + zeta e3
    kvx = vx + wy * rhz - wz * rhy
    kvy = vy + wz * rhx - wx * rhz
    kvz = vz + wx * rhy - wy * rhx + zeta
    # bias acceleration b_i = w x v + w x (w x rho) + 2 zeta (w x e3)
    wrx, wry, wrz = wy * rhz - wz * rhy, wz * rhx - wx * rhz, wx * rhy - wy * rhx
    bix = bx_c + (wy * wrz - wz * wry) + 2.0 * zeta * wy
    biy = by_c + (wz * wrx - wx * wrz) - 2.0 * zeta * wx
    biz = bz_c + (wx * wry - wy * wrx)
    ws[WS_TBIAS] += mk * bix
    ws[WS_TBIAS + 1] += mk * biy
    ws[WS_TBIAS + 2] += mk * biz
    # rotational bias: rho x (mk b_i)
    ws[WS_RBIAS] -= mk * (rhy * biz - rhz * biy)
    ws[WS_RBIAS + 1] -= mk * (rhz * bix - rhx * biz)
    ws[WS_RBIAS + 2] -= mk * (rhx * biy - rhy * bix)
    # mass matrix: translation-rotation coupling -mk [rho]x, rotation block -mk [rho]x[rho]x
    M[0 * 10 + 4] += mk * rhz
    M[0 * 10 + 5] -= mk * rhy
    M[1 * 10 + 3] -= mk * rhz
    M[1 * 10 + 5] += mk * rhx
    M[2 * 10 + 3] += mk * rhy
    M[2 * 10 + 4] -= mk * rhx
    M[33] += mk * (rhy * rhy + rhz * rhz)
    M[44] += mk * (rhx * rhx + rhz * rhz)
    M[55] += mk * (rhx * rhx + rhy * rhy)
    M[34] -= mk * rhx * rhy
    M[35] -= mk * rhx * rhz
    M[45] -= mk * rhy * rhz
    # knuckle slider column: e3 (translation), rho x e3 = (rhy, -rhx, 0) (rotation), mk (own)
    c = 6 + i
    M[2 * 10 + c] = mk
    M[3 * 10 + c] = mk * rhy
    M[4 * 10 + c] = -mk * rhx
    M[c * 10 + c] = mk
    # gravity on the knuckle
    ws[WS_FORCE] += mk * gbx
    ws[WS_FORCE + 1] += mk * gby
    ws[WS_FORCE + 2] += mk * gbz
    ws[WS_MOMENT] += rhy * mk * gbz - rhz * mk * gby
    ws[WS_MOMENT + 1] += rhz * mk * gbx - rhx * mk * gbz
    ws[WS_MOMENT + 2] += rhx * mk * gby - rhy * mk * gbx
    return rhx, rhy, rhz, kvx, kvy, kvz, biz


@njit(cache=True)
def tyre(x, p, road, i, tp, rhx, rhy, rhz, kvx, kvy, kvz, steer, ws, y):
    """Tyre i at the contact point straight below its wheel centre: slips, TMeasy forces with the deflection
    dynamics, the force and moment on the chassis. Returns the force in body axes (y, z), the longitudinal tyre
    force, the load and the dynamic radius."""
    R = ws[WS_ROT:WS_ROT + 9]
    wx, wy, wz = x[L.P], x[L.Q], x[L.R]
    # wheel centre in world axes, and its world velocity
    pwx = x[L.X] + R[0] * rhx + R[1] * rhy + R[2] * rhz
    pwy = x[L.Y] + R[3] * rhx + R[4] * rhy + R[5] * rhz
    pwz = x[L.Z] + R[6] * rhx + R[7] * rhy + R[8] * rhz
    vwx = R[0] * kvx + R[1] * kvy + R[2] * kvz
    vwy = R[3] * kvx + R[4] * kvy + R[5] * kvz
    vwz = R[6] * kvx + R[7] * kvy + R[8] * kvz
    # contact point straight below; velocity of the knuckle point there: v_wc + omega_w x (0, 0, -h)
    h = pwz
    oww_x = R[0] * wx + R[1] * wy + R[2] * wz
    oww_y = R[3] * wx + R[4] * wy + R[5] * wz
    vpx = vwx - oww_y * h
    vpy = vwy + oww_x * h
    # wheel heading from the spin axis R Rz(delta) e2 projected on the road
    sd, cd = math.sin(steer), math.cos(steer)
    eyx = -R[0] * sd + R[1] * cd
    eyy = -R[3] * sd + R[4] * cd
    n_ = math.sqrt(eyx * eyx + eyy * eyy)
    exx, exy = eyy / n_, -eyx / n_          # e_x = e_spin x n, normalised
    lyx, lyy = -exy, exx                    # e_y = n x e_x
    # vertical force: radial spring and damper, none when lifted
    defl = tp[T_R0] - h
    fz = 0.0
    if defl > 0.0:
        fz = max(tp[T_CZ] * defl - tp[T_DZ] * vwz, 0.0)
    rs = tp[T_R0] - max(defl, 0.0)
    rd = (2.0 * tp[T_R0] + rs) / 3.0
    ws[WS_RD + i] = rd
    vcx = vpx * exx + vpy * exy
    vcy = vpx * lyx + vpy * lyy
    om = x[L.OMEGA + i]
    vslip = vcx - rd * om
    vstar = rd * abs(om) + tp[T_VN]
    sx, sy = -vslip / vstar, -vcy / vstar
    mu = road_mu(road, pwx, pwy)
    fxs, fys, gx, gy = combined(sx, sy, fz, mu, tp)
    # Rill's first-order deflection dynamics: c e + d e' = steady force at slip velocity incl. e'
    den_x = vstar * tp[T_DX] + gx
    den_y = vstar * tp[T_DY] + gy
    ax_ = vstar * tp[T_CX] / den_x
    bx_ = -gx * vslip / den_x
    ay_ = vstar * tp[T_CY] / den_y
    by_ = -gy * vcy / den_y
    xe, ye = x[L.XE + i], x[L.YE + i]
    ftx = tp[T_CX] * xe + tp[T_DX] * (bx_ - ax_ * xe)
    fty = tp[T_CY] * ye + tp[T_DY] * (by_ - ay_ * ye)
    if fz <= 0.0:
        ftx = fty = 0.0
    ws[WS_XA + i], ws[WS_XB + i], ws[WS_YA + i], ws[WS_YB + i] = ax_, bx_, ay_, by_
    # tyre force in world then body axes
    fwx = ftx * exx + fty * lyx
    fwy = ftx * exy + fty * lyy
    fwz = fz
    fbx = R[0] * fwx + R[3] * fwy + R[6] * fwz
    fby = R[1] * fwx + R[4] * fwy + R[7] * fwz
    fbz = R[2] * fwx + R[5] * fwy + R[8] * fwz
    # contact point relative to the chassis CG in body axes: rho + R^T (0, 0, -h)
    cpx, cpy, cpz = rhx - R[6] * h, rhy - R[7] * h, rhz - R[8] * h
    ws[WS_FORCE] += fbx
    ws[WS_FORCE + 1] += fby
    ws[WS_FORCE + 2] += fbz
    ws[WS_MOMENT] += cpy * fbz - cpz * fby
    ws[WS_MOMENT + 1] += cpz * fbx - cpx * fbz
    ws[WS_MOMENT + 2] += cpx * fby - cpy * fbx
    y[L.Y_FZ + i] = fz
    y[L.Y_FX + i] = ftx
    y[L.Y_FY + i] = fty
    y[L.Y_SX + i] = sx
    y[L.Y_SY + i] = sy
    y[L.Y_MU + i] = mu
    y[L.Y_RD + i] = rd
    return fby, fbz, ftx, fz, rd


@njit(cache=True)
def wheel_spin(x, u, p, i, tp, ftx, fz, rd, ws, y):
    """Wheel i's spin: drive minus tyre minus rolling resistance; the brake is resolved by the integrator."""
    td = p[L.P_DRIVE_SPLIT + i] * min(max(u[L.U_DRIVE], -0.3 * p[L.P_MAX_DRIVE]), p[L.P_MAX_DRIVE])
    vc = rd * x[L.OMEGA + i]
    trr = tp[T_RR] * fz * rd * vc / (abs(vc) + SPIN_EPS)
    ws[WS_TAU + i] = td - rd * ftx - trr
    ws[WS_TBCAP + i] = actuators.brake_capacity(x, p, i)
    y[L.Y_DRIVE + i] = td


@njit(cache=True)
def chassis_solve(p, ws, y):
    """The coupled equations of chassis and knuckles: mass matrix made symmetric, right-hand side, Cholesky."""
    M = ws[WS_M:WS_M + 100]
    mc = p[L.P_MC]
    mtot = ws[WS_MTOT]
    M[0] = M[11] = M[22] = mtot
    # symmetric fill
    for r in range(10):
        for c in range(r + 1, 10):
            M[c * 10 + r] = M[r * 10 + c]
    rhs = ws[WS_RHS:WS_RHS + 10]
    rhs[0] = ws[WS_FORCE] - mc * ws[WS_OMV] - ws[WS_TBIAS]
    rhs[1] = ws[WS_FORCE + 1] - mc * ws[WS_OMV + 1] - ws[WS_TBIAS + 1]
    rhs[2] = ws[WS_FORCE + 2] - mc * ws[WS_OMV + 2] - ws[WS_TBIAS + 2]
    rhs[3] = ws[WS_MOMENT] + ws[WS_RBIAS]
    rhs[4] = ws[WS_MOMENT + 1] + ws[WS_RBIAS + 1]
    rhs[5] = ws[WS_MOMENT + 2] + ws[WS_RBIAS + 2]
    acc = ws[WS_ACC:WS_ACC + 10]
    cholesky_solve(M, rhs, 10, acc)
    for k in range(3):
        y[L.Y_VDOT + k] = acc[k]
        y[L.Y_WDOT + k] = acc[3 + k]
