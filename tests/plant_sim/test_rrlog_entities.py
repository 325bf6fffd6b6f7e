"""What the plant logs for the 3-D view: the car's pose."""


def test_car_pose_quaternion_matches_the_plant_rotation():
    import numpy as np
    from plant_sim.rrlog_entities import quaternion_zyx
    from plant_sim.signals import _rotation
    yaw, pitch, roll = np.array([0.7, -2.0]), np.array([-0.2, 0.05]), np.array([0.3, -0.1])
    for (x, y, z, w), m in zip(quaternion_zyx(yaw, pitch, roll), _rotation(yaw, pitch, roll)):
        q = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                      [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                      [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])
        assert np.allclose(q, m, atol=1e-12)
