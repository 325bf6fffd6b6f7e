"""The ISO 3888-2 course against the standard's definition, its reference line against the problem it solves (inside
the corridor, straight before and after, no line through the corridor smoother), the bound-constrained QP on
hand-solved problems and its optimality conditions, and cone hits of hand-placed poses."""
from __future__ import annotations

import math

import numpy as np
import pytest

from plant_sim.course import CONE_RADIUS_M, COURSE_LENGTH_M, _box_qp, cones, cones_hit, lanes, reference_line

WIDTHS = [1.6, 1.84, 2.0]


# --- geometry -----------------------------------------------------------------------------------------------

@pytest.mark.parametrize("w", WIDTHS)
@pytest.mark.parametrize("x0", [0.0, 40.0])
def test_lanes_follow_the_standard(w, x0):
    entry, side, exit_ = lanes(w, x0)
    # lengths: 12 m lane, 13.5 m gap, 11 m lane, 12.5 m gap, 12 m lane
    assert entry.x_start_m == x0
    assert [entry.x_end_m - entry.x_start_m, side.x_start_m - entry.x_end_m, side.x_end_m - side.x_start_m,
            exit_.x_start_m - side.x_end_m, exit_.x_end_m - exit_.x_start_m] == pytest.approx([12, 13.5, 11, 12.5, 12])
    assert exit_.x_end_m - x0 == pytest.approx(COURSE_LENGTH_M) and COURSE_LENGTH_M == 61.0
    # widths: 1.1 w + 0.25, w + 1, 3 m
    assert entry.y_left_m - entry.y_right_m == pytest.approx(1.1 * w + 0.25)
    assert side.y_left_m - side.y_right_m == pytest.approx(w + 1.0)
    assert exit_.y_left_m - exit_.y_right_m == pytest.approx(3.0)
    assert entry.centre_m == pytest.approx(0.0)                             # the entry lane on y = 0
    assert side.y_right_m - entry.y_left_m == pytest.approx(1.0)            # 1 m lateral offset, to the left
    assert exit_.y_right_m == pytest.approx(entry.y_right_m)                # exit edge aligned with the entry's


@pytest.mark.parametrize("w", WIDTHS)
def test_cones_stand_on_both_edges_at_start_middle_and_end_of_each_lane(w):
    x0 = 40.0
    got = cones(w, x0)
    assert got.shape == (18, 2)
    want = set()
    for lane in lanes(w, x0):
        for x in (lane.x_start_m, 0.5 * (lane.x_start_m + lane.x_end_m), lane.x_end_m):
            # the cone's centre one radius outside the edge: its inner side on the edge
            want |= {(round(x, 9), round(lane.y_right_m - CONE_RADIUS_M, 9)),
                     (round(x, 9), round(lane.y_left_m + CONE_RADIUS_M, 9))}
    assert {(round(x, 9), round(y, 9)) for x, y in got} == want
    xs = sorted({round(x, 9) for x, _ in got})
    assert xs == [x0, x0 + 6, x0 + 12, x0 + 25.5, x0 + 31, x0 + 36.5, x0 + 49, x0 + 55, x0 + 61]


# --- the reference line -------------------------------------------------------------------------------------

def band(w: float, x0: float, margin: float, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Where the body's centreline may be, from the lanes: half a width and the margin inside each lane's edges."""
    lo, hi = np.full_like(x, -np.inf), np.full_like(x, np.inf)
    for lane in lanes(w, x0):
        inside = (x >= lane.x_start_m - 1e-9) & (x <= lane.x_end_m + 1e-9)
        lo[inside] = lane.y_right_m + w / 2 + margin
        hi[inside] = lane.y_left_m - w / 2 - margin
    return lo, hi


def curvature_objective(y: np.ndarray) -> float:
    """The line's discrete curvature objective: sum of squared second differences on its grid."""
    return float(np.sum(np.diff(y, 2) ** 2))


@pytest.fixture(scope="module", params=[(1.84, 40.0, 0.1), (1.6, 10.0, 0.2), (2.0, 40.0, 0.0)])
def line(request):
    w, x0, margin = request.param
    return w, x0, margin, reference_line(w, x0, margin)


def test_reference_line_stays_inside_the_corridor(line):
    w, x0, margin, ref = line
    x = np.linspace(x0 - 10.0, x0 + COURSE_LENGTH_M + 10.0, 20001)          # between the grid points too
    y = np.interp(x, ref[:, 0], ref[:, 1])
    lo, hi = band(w, x0, margin, x)
    assert np.all(y >= lo - 1e-9) and np.all(y <= hi + 1e-9)
    assert np.all(np.diff(ref[:, 0]) > 0) and ref[-1, 0] >= x0 + COURSE_LENGTH_M + 200.0 - 0.5


def test_reference_line_is_straight_before_and_after_the_course(line):
    w, x0, margin, ref = line
    entry, _, exit_ = lanes(w, x0)
    x, y = ref[:, 0], ref[:, 1]
    assert x[0] <= x0 - 20.0
    assert np.all(y[x <= x0 - 20.0] == entry.centre_m)
    assert np.all(y[x >= exit_.x_end_m + 5.0] == pytest.approx(exit_.centre_m, abs=1e-12))
    assert reference_line(w, x0, margin, x_end_m=exit_.x_end_m + 500.0)[-1, 0] >= exit_.x_end_m + 500.0


def qp_grid(ref: np.ndarray, x0: float, w: float) -> np.ndarray:
    """The part of the line the QP solved (the tail beyond is a constant continuation)."""
    return ref[:, 0] <= lanes(w, x0)[2].x_end_m + 10.0 + 1e-9


def smoothed_step(x: np.ndarray, w: float, x0: float) -> np.ndarray:
    """A feasible line built by hand: each lane's centre, half-cosine transitions across the gaps."""
    entry, side, exit_ = lanes(w, x0)

    def blend(x, a, b, ya, yb):
        s = np.clip((x - a) / (b - a), 0.0, 1.0)
        return ya + (yb - ya) * 0.5 * (1 - np.cos(math.pi * s))

    y = blend(x, entry.x_end_m, side.x_start_m, entry.centre_m, side.centre_m)
    return np.where(x <= side.x_end_m, y, blend(x, side.x_end_m, exit_.x_start_m, side.centre_m, exit_.centre_m))


def test_no_feasible_line_is_smoother(line):
    w, x0, margin, ref = line
    sel = qp_grid(ref, x0, w)
    x, y = ref[sel, 0], ref[sel, 1]
    entry, _, exit_ = lanes(w, x0)
    lo, hi = band(w, x0, margin, x)
    lo[x <= x0 - 20.0] = hi[x <= x0 - 20.0] = entry.centre_m                 # straight before and after
    lo[x >= exit_.x_end_m + 5.0] = hi[x >= exit_.x_end_m + 5.0] = exit_.centre_m
    best = curvature_objective(y)
    alternatives = [smoothed_step(x, w, x0)]
    rng = np.random.default_rng(3)
    for scale in (1e-3, 1e-2, 0.1):
        for _ in range(20):
            alternatives.append(np.clip(y + scale * rng.standard_normal(y.size), lo, hi))
    for k, alt in enumerate(alternatives):
        assert np.all(alt >= lo - 1e-12) and np.all(alt <= hi + 1e-12), k        # feasible
        assert best <= curvature_objective(alt) + 1e-12, k
    assert best < 0.5 * curvature_objective(alternatives[0])                 # and well below the hand-made line


# --- the QP -------------------------------------------------------------------------------------------------

def kkt_violation(y: np.ndarray, lo: np.ndarray, hi: np.ndarray, tol: float = 1e-8) -> list[str]:
    """Optimality conditions of min |D2 y|^2 s.t. lo <= y <= hi (convex: they are sufficient): feasible; the
    gradient zero where no bound is active, >= 0 at an active lower bound, <= 0 at an active upper one."""
    n = y.size
    d2 = np.zeros((n - 2, n))
    for i in range(n - 2):
        d2[i, i:i + 3] = (1.0, -2.0, 1.0)
    grad = 2 * d2.T @ (d2 @ y)
    bad = []
    for i in range(n):
        at_lo, at_hi = abs(y[i] - lo[i]) <= tol, abs(y[i] - hi[i]) <= tol
        if y[i] < lo[i] - tol or y[i] > hi[i] + tol:
            bad.append(f"{i}: infeasible")
        elif at_lo and at_hi:
            continue                                    # fixed
        elif at_lo and grad[i] < -tol:
            bad.append(f"{i}: at its lower bound with gradient {grad[i]}")
        elif at_hi and grad[i] > tol:
            bad.append(f"{i}: at its upper bound with gradient {grad[i]}")
        elif not at_lo and not at_hi and abs(grad[i]) > tol:
            bad.append(f"{i}: free with gradient {grad[i]}")
    return bad


def test_qp_lower_bound_by_hand():
    """Ends fixed at 0, the middle at least 1: by symmetry y1 = y3 = a, f = 2 (1 - 2a)^2 + 4 (a - 1)^2 is least at
    a = 2/3; the bound's multiplier (gradient 4/3 > 0) shows it active."""
    inf = np.inf
    lo, hi = np.array([0.0, -inf, 1.0, -inf, 0.0]), np.array([0.0, inf, inf, inf, 0.0])
    y = _box_qp(lo, hi)
    assert y == pytest.approx([0.0, 2 / 3, 1.0, 2 / 3, 0.0], abs=1e-9)
    assert curvature_objective(y) == pytest.approx(2 / 3, abs=1e-9)
    assert kkt_violation(y, lo, hi) == []


def test_qp_upper_bound_by_hand():
    """Ends fixed at 0 and 4 (the straight line y = i), the middle at most 1: y = [0, 1/3, 1, 7/3, 4]."""
    inf = np.inf
    lo, hi = np.array([0.0, -inf, -inf, -inf, 4.0]), np.array([0.0, inf, 1.0, inf, 4.0])
    y = _box_qp(lo, hi)
    assert y == pytest.approx([0.0, 1 / 3, 1.0, 7 / 3, 4.0], abs=1e-9)
    assert kkt_violation(y, lo, hi) == []


def test_qp_inactive_bound_gives_the_unconstrained_line():
    inf = np.inf
    lo, hi = np.array([0.0, -inf, -5.0, -inf, 4.0]), np.array([0.0, inf, 5.0, inf, 4.0])
    assert _box_qp(lo, hi) == pytest.approx([0.0, 1.0, 2.0, 3.0, 4.0], abs=1e-9)


def test_qp_random_small_problems_meet_the_optimality_conditions():
    rng = np.random.default_rng(11)
    for trial in range(40):
        n = int(rng.integers(5, 12))
        centre = rng.normal(0.0, 1.0, n)
        width = rng.uniform(0.05, 1.0, n)
        lo, hi = centre - width, centre + width
        loose = rng.random(n) < 0.3
        lo[loose], hi[loose] = -np.inf, np.inf
        lo[0] = hi[0] = rng.normal()                                          # both ends fixed
        lo[-1] = hi[-1] = rng.normal()
        y = _box_qp(lo, hi)
        assert kkt_violation(y, lo, hi, tol=1e-7) == [], (trial, lo, hi, y)
        for _ in range(20):                                                   # and no random feasible point lower
            other = np.clip(y + rng.normal(0.0, 0.3, n), lo, hi)
            assert curvature_objective(y) <= curvature_objective(other) + 1e-12


def test_the_full_reference_line_meets_the_optimality_conditions():
    w, x0, margin = 1.84, 40.0, 0.1
    ref = reference_line(w, x0, margin)
    sel = qp_grid(ref, x0, w)
    x, y = ref[sel, 0], ref[sel, 1]
    entry, _, exit_ = lanes(w, x0)
    lo, hi = band(w, x0, margin, x)
    lo[x <= x0 - 20.0] = hi[x <= x0 - 20.0] = entry.centre_m
    lo[x >= exit_.x_end_m + 5.0] = hi[x >= exit_.x_end_m + 5.0] = exit_.centre_m
    assert kkt_violation(y, lo, hi, tol=1e-7) == []


def test_a_margin_leaving_no_room_is_refused():
    with pytest.raises(ValueError, match="leaves no room"):
        reference_line(1.84, 40.0, margin_m=0.22)           # the entry lane leaves (0.1 w + 0.25) / 2 = 0.217 m a side


# --- cone hits ----------------------------------------------------------------------------------------------

W, LENGTH, FRONT, X0 = 1.84, 4.85, 2.15, 40.0     # body width, length, CG to the front bumper; course start


def hits(*poses: tuple[float, float, float]) -> list[int]:
    return cones_hit(np.array(poses, dtype=float), W, LENGTH, FRONT, X0)


def cone_index(x: float, y_sign: float, lane: int = 0) -> int:
    cs = cones(W, X0)
    matches = [i for i, (cx, cy) in enumerate(cs) if abs(cx - x) < 1e-9 and cy * y_sign > 0
               and lanes(W, X0)[lane].x_start_m - 1e-9 <= cx <= lanes(W, X0)[lane].x_end_m + 1e-9]
    assert len(matches) == 1
    return matches[0]


def test_no_pose_near_a_cone_hits_nothing():
    assert hits((X0 - 30.0, 0.0, 0.0), (X0 + 6.0, 0.0, 0.0), (X0 + 200.0, 5.0, 1.0)) == []


def test_the_front_bumper_reaches_the_first_cones_only_when_in_line_with_them():
    entry = lanes(W, X0)[0]
    left_y = entry.y_left_m + CONE_RADIUS_M                                   # the first left cone's centre
    inside = left_y - (W / 2 + CONE_RADIUS_M) + 0.01                          # the body's side 1 cm into it
    outside = left_y - (W / 2 + CONE_RADIUS_M) - 0.01
    at_cone = X0 - FRONT                                                      # bumper at the cone's centre
    assert hits((at_cone, inside, 0.0)) == [cone_index(X0, +1)]
    assert hits((at_cone, outside, 0.0)) == []
    assert hits((X0 - FRONT - CONE_RADIUS_M - 0.01, inside, 0.0)) == []       # 1 cm short of touching it
    assert hits((X0 - FRONT - CONE_RADIUS_M + 0.01, inside, 0.0)) == [cone_index(X0, +1)]
    # behind it: the rear bumper LENGTH behind the front still touches it, 1 cm more does not
    assert hits((X0 + LENGTH - FRONT + CONE_RADIUS_M - 0.01, inside, 0.0)) == [cone_index(X0, +1)]
    assert hits((X0 + LENGTH - FRONT + CONE_RADIUS_M + 0.01, inside, 0.0)) == []


def test_a_car_across_the_lane_hits_both_of_its_cones():
    # yawed 90 deg at the entry lane's first cones: the body's length spans the lane (1.1 w + 0.25 wide)
    both = sorted([cone_index(X0, +1), cone_index(X0, -1)])
    assert hits((X0, 0.0, math.pi / 2)) == both
    assert hits((X0, 0.0, -math.pi / 2)) == both
    assert hits((X0, 0.0, 0.0)) == []                                          # along it: clear of both


def test_hits_along_a_trajectory_are_collected_once_and_sorted():
    entry = lanes(W, X0)[0]
    y = entry.y_right_m - CONE_RADIUS_M + W / 2                               # the right side through the cones' centres
    x = np.arange(X0 - 10.0, X0 + 20.0, 0.1)
    got = cones_hit(np.column_stack([x, np.full_like(x, y), np.zeros_like(x)]), W, LENGTH, FRONT, X0)
    assert got == sorted(cone_index(cx, -1) for cx in (X0, X0 + 6.0, X0 + 12.0))
