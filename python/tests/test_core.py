"""Round trips of the core's types through Python: shapes, dtypes, units, errors."""
import math

import numpy as np
import pytest

import fruitcover


def test_scene_fruits_and_export(paper1, tmp_path):
    assert len(paper1.fruits) == 14
    fruit = paper1.fruits[0]
    assert fruit.id == 1
    assert fruit.center.shape == (3,) and fruit.center.dtype == np.float64
    assert np.all(fruit.box_min <= fruit.center) and np.all(fruit.center <= fruit.box_max)
    assert 0.001 < fruit.surface_area() < 0.05  # m²: a 5–9 cm pepper
    low, high = paper1.plant_bounds
    assert np.all(low < high)
    out = tmp_path / "plants.ply"
    paper1.export(str(out), plants_only=True)
    assert out.stat().st_size > 1000


def test_scene_errors_name_the_input(tmp_path):
    with pytest.raises(fruitcover.InputError, match="exactly one of world and scenario"):
        fruitcover.Scene()
    with pytest.raises(ValueError, match="no_such.world"):
        fruitcover.Scene(world=str(tmp_path / "no_such.world"))
    with pytest.raises(fruitcover.InputError, match="paper-9"):
        fruitcover.Scene(scenario="paper-9")


def test_look_at_and_pose_checks():
    pose = fruitcover.look_at([0.0, -0.1, 0.8], [0.05, 0.56, 0.4])
    assert pose.shape == (4, 4) and pose.dtype == np.float64
    np.testing.assert_allclose(pose[:3, :3].T @ pose[:3, :3], np.eye(3), atol=1e-12)
    forward = pose[:3, 0]  # the camera body's x axis looks at the target
    to_target = np.array([0.05, 0.66, -0.4]) / np.linalg.norm([0.05, 0.66, -0.4])
    np.testing.assert_allclose(forward, to_target, atol=1e-12)


def test_renderer_images(paper1):
    renderer = fruitcover.Renderer(paper1)
    pose = fruitcover.look_at([0.0, -0.1, 0.8], [0.05, 0.56, 0.4])
    frame = renderer.render_rgbd(pose)
    assert frame["color"].shape == (480, 640, 3) and frame["color"].dtype == np.uint8
    assert frame["depth"].shape == (480, 640) and frame["depth"].dtype == np.float32
    assert frame["labels"].dtype == np.uint16
    finite = np.isfinite(frame["depth"])
    assert finite.mean() > 0.5
    assert frame["depth"][finite].min() >= 0.15 and frame["depth"][finite].max() <= 3.0  # the camera's range
    fruit_pixels = frame["labels"] > 0
    assert fruit_pixels.sum() > 100
    # Fruit is red: RGB order (red channel first) where the labels say fruit.
    colors = frame["color"][fruit_pixels].astype(int)
    assert np.median(colors[:, 0] - colors[:, 2]) > 30
    mask = fruitcover.detect_roi(frame["color"])
    assert mask.shape == (480, 640) and mask.dtype == np.uint8
    assert (mask[fruit_pixels] == 255).mean() > 0.8
    array = renderer.render_array(pose)
    assert len(array["color"]) == 9 and len(array["poses"]) == 9
    np.testing.assert_allclose(array["poses"][4], pose, atol=1e-12)  # the centre camera
    with pytest.raises(fruitcover.InputError, match="4×4"):
        renderer.render_rgbd(np.eye(3))
    with pytest.raises(fruitcover.InputError, match="rigid"):
        renderer.render_rgbd(2 * np.eye(4))


def test_images_are_shared_not_copied(paper1):
    renderer = fruitcover.Renderer(paper1)
    frame = renderer.render_rgbd(fruitcover.look_at([0.0, -0.1, 0.8], [0.05, 0.56, 0.4]))
    depth = frame["depth"]
    assert depth.base is not None and not depth.flags["OWNDATA"]  # a view of the C++ image
    del frame
    assert np.isfinite(depth).any()  # still valid: the array keeps the image alive


def test_map_insert_query_save_load(paper1, tmp_path):
    renderer = fruitcover.Renderer(paper1)
    roi_map = fruitcover.RoiMap(resolution=0.01)
    for eye in ([0.2, 0.0, 0.7], [-0.3, 0.05, 0.6], [0.6, 0.1, 0.6]):
        pose = fruitcover.look_at(eye, [0.0, 0.56, 0.4])
        frame = renderer.render_rgbd(pose)
        roi_map.insert_frame(frame["color"], frame["depth"], pose)
    counts = roi_map.counts()
    assert counts["roi_voxels"] > 100 and counts["occupied_voxels"] > counts["roi_voxels"]
    roi = roi_map.roi_voxels()
    assert roi.shape == (counts["roi_voxels"], 3)
    assert all(roi_map.is_roi(p) for p in roi[:20])
    assert roi_map.state(roi[0]) == "occupied"
    assert roi_map.state([0.2, 0.0, 0.7]) == "free"  # the camera's own position
    assert roi_map.state([5.0, 5.0, 5.0]) == "unknown"
    assert roi_map.roi_frontiers().shape[1] == 3
    clusters = roi_map.clusters(min_voxels=10)
    assert clusters and all(c["voxels"] >= 10 for c in clusters)
    fruits = roi_map.fruit_instances()
    assert fruits and fruits[0]["rotation"].shape == (3, 3)
    occupied = roi_map.occupied_voxels()
    assert occupied["centers"].shape[0] == counts["occupied_voxels"] == occupied["roi"].shape[0]
    metrics = fruitcover.evaluate(roi_map, paper1)
    assert metrics["gt_fruits"] == 14 and 0.0 < metrics["covered_roi_volume"] <= 1.0
    path = tmp_path / "map.ot"
    roi_map.save(str(path))
    again = fruitcover.RoiMap.load(str(path))
    assert again.counts() == counts
    np.testing.assert_array_equal(np.sort(again.roi_voxels(), axis=0), np.sort(roi, axis=0))


def test_map_points_and_log_odds():
    roi_map = fruitcover.RoiMap(resolution=0.05)
    points = np.array([[1.0, 0.0, 0.0], [1.0, 0.2, 0.0]], dtype=np.float32)
    inserted = roi_map.insert_points([0.0, 0.0, 0.0], points, roi=np.array([True, False]))
    assert inserted == 2
    assert roi_map.state([1.0, 0.0, 0.0]) == "occupied" and roi_map.is_roi([1.0, 0.0, 0.0])
    assert not roi_map.is_roi([1.0, 0.2, 0.0])
    assert roi_map.state([0.5, 0.0, 0.0]) == "free"
    with pytest.raises(fruitcover.InputError, match="N×3"):
        roi_map.insert_points([0, 0, 0], np.zeros((3, 2)))


def test_map_small_clouds_from_any_origin():
    # Issue 35, item 2: a ray ending on a voxel face ([0, 0, 0.5] to [0, 1, 0]) wrote past the
    # inserter's index ("double free or corruption" when the map went). Run under ASan in CI.
    for end in ([0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.5, 1.0, 0.0]):
        roi_map = fruitcover.RoiMap()
        assert roi_map.insert_points(np.array([0.0, 0.0, 0.5]), np.array([end])) == 1
        assert roi_map.state(end) == "occupied"
        del roi_map
    rng = np.random.default_rng(35)
    for _ in range(200):
        roi_map = fruitcover.RoiMap()
        origin = np.round(rng.uniform(-2, 2, 3) * 20) / 20
        points = rng.uniform(-3, 3, (int(rng.integers(1, 11)), 3))
        on_grid = rng.uniform(size=points.shape) < 0.5  # voxel faces and centres
        points[on_grid] = np.round(points[on_grid] * 20) / 20
        assert roi_map.insert_points(origin, points.astype(np.float32)) == len(points)
        for p in points.astype(np.float32):
            assert roi_map.state(p.astype(float)) == "occupied"


def test_robot_kinematics_round_trip_and_planning(paper1):
    robot = fruitcover.Robot(arm="ur5", base="static")
    assert robot.dof == 6
    pose = robot.camera_pose(robot.start)
    solutions = robot.inverse(pose)
    assert solutions
    for q in solutions:
        np.testing.assert_allclose(robot.camera_pose(q), pose, atol=1e-9)  # FK ∘ IK
    assert robot.reachable(pose)
    far = np.eye(4)
    far[:3, 3] = [5.0, 5.0, 5.0]
    assert not robot.reachable(far)
    goal = pose.copy()
    goal[:3, 3] += pose[:3, :3] @ np.array([0.0, 0.05, 0.05])
    plan = robot.plan(robot.start, goal, scene=paper1)
    assert plan["ok"], plan["message"]
    assert plan["waypoints"].shape[1] == 6 and plan["duration"] > 0.0
    np.testing.assert_allclose(robot.camera_pose(plan["waypoints"][-1]), goal, atol=1e-6)
    with pytest.raises(fruitcover.InputError, match="6 numbers"):
        robot.camera_pose([0.0, 1.0])
    with pytest.raises(fruitcover.InputError, match="arm"):
        fruitcover.Robot(arm="ur99")
    gantry = fruitcover.Robot(base="gantry")
    assert gantry.dof == 9


def test_planners_and_configuration():
    names = fruitcover.planners()
    assert {"combined", "global", "random", "m2s"} <= set(names)
    text = fruitcover.default_config()
    assert "global_planner:" in text and "# " in text
    with pytest.raises(fruitcover.InputError, match="trial.planner"):
        fruitcover.run_trial(scenario="paper-1", planner="nonsense", budget=5)
    with pytest.raises(fruitcover.InputError, match="global_planner.alpha"):
        fruitcover.run_trial(scenario="paper-1", budget=5, set=["global_planner.alpha=banana"])
    assert math.isfinite(fruitcover.CameraIntrinsics().fx)
