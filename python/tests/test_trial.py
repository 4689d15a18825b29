"""Whole trials and the environment from Python: the CLI's results, determinism, no leaks."""
import subprocess

import numpy as np
import pytest

import fruitcover

SMALL_CAMERA = ["camera.width=80", "camera.height=60", "camera.fx=47.67", "camera.fy=47.67", "camera.cx=40.5",
                "camera.cy=30.5"]


def test_the_readme_one_liner():
    summary = fruitcover.run_trial(scenario="paper-1", planner="combined", budget=30, seed=1)
    assert isinstance(summary["detected_rois"], int)
    assert 10 <= summary["detected_rois"] <= 14
    assert summary["plan_duration_s"] >= 30.0
    assert summary["planner"] == "combined" and summary["seed"] == 1
    assert summary["config"]["trial"]["budget"] == 30
    assert summary["fruits"] and "center" in summary["fruits"][0]


def test_metrics_csv_is_byte_identical_to_the_cli(tmp_path, cli):
    fruitcover.run_trial(scenario="paper-1", planner="global", budget=20, seed=3, out=str(tmp_path / "py"))
    subprocess.run([cli, "-q", "run", "--scenario", "paper-1", "--planner", "global", "--budget", "20", "--seed", "3",
                    "--out", str(tmp_path / "cli")], check=True, stdout=subprocess.DEVNULL)
    ours = (tmp_path / "py" / "metrics.csv").read_bytes()
    theirs = (tmp_path / "cli" / "metrics.csv").read_bytes()
    assert ours == theirs
    assert (tmp_path / "py" / "summary.json").exists() and (tmp_path / "py" / "map.ot").exists()


def test_read_metrics_gives_the_declared_columns_and_refuses_corrupt_files(tmp_path):
    summary = fruitcover.run_trial(scenario="paper-1", planner="global", budget=10, seed=2, out=str(tmp_path / "t"))
    table = fruitcover.read_metrics(str(tmp_path / "t" / "metrics.csv"))
    declared = fruitcover.metrics_columns()
    assert list(table) == [c["name"] for c in declared]
    assert table["kind"][0] == "start"
    assert len(table["step"]) == summary["motions"] + 1
    assert table["detected_rois"][-1] == summary["detected_rois"]
    # summary.json names every declared metric the same way.
    metric_names = [c["name"] for c in declared[declared.index(next(c for c in declared if c["name"] == "detected_rois")):]]
    assert all(name in summary for name in metric_names)
    text = (tmp_path / "t" / "metrics.csv").read_text().splitlines()
    cells = text[1].split(",")
    cells[4] = "abc"
    (tmp_path / "bad.csv").write_text("\n".join([text[0], ",".join(cells)]) + "\n")
    with pytest.raises(fruitcover.InputError, match=r"bad.csv: line 2: column 'plan_duration_s': expected a finite number, got 'abc'"):
        fruitcover.read_metrics(str(tmp_path / "bad.csv"))


def test_environment_shapes_and_planner_steps_match_the_trial(tmp_path):
    fruitcover.run_trial(scenario="paper-1", planner="global", budget=15, seed=2, out=str(tmp_path / "trial"))
    trial = fruitcover.read_metrics(str(tmp_path / "trial" / "metrics.csv"))
    env = fruitcover.Environment(scenario="paper-1", planner="global", budget=15, seed=2, candidates=False)
    observation, info = env.reset()
    assert observation["color"].shape == (480, 640, 3) and observation["color"].dtype == np.uint8
    assert observation["depth"].dtype == np.float32
    assert observation["pose"].shape == (4, 4) and observation["joints"].shape == (6,)
    assert info["plan_duration"] == 0.0
    start_value = env.metrics()["covered_roi_volume"]
    rewards, terminated, truncated, idle, moves = [], False, False, 0, 0
    while not (terminated or truncated) and idle < 10:
        observation, reward, terminated, truncated, info = env.step("planner")
        idle = 0 if info["moved"] else idle + 1
        moves += 1 if info["moved"] else 0
        rewards.append(reward)
    # Each planner step that moved is the trial's next metrics.csv row (written with 6 decimals).
    assert env.plan_duration == pytest.approx(trial["plan_duration_s"][moves], abs=5e-7)
    assert env.metrics()["covered_roi_volume"] == pytest.approx(trial["covered_roi_volume"][moves], abs=5e-7)
    # Rewards are the metric's gains: they sum to its final value less its value after reset.
    assert sum(rewards) == pytest.approx(env.metrics()["covered_roi_volume"] - start_value, abs=1e-12)
    # The map with its fruit instances, as a RoiMap.
    assert env.map.counts()["roi_voxels"] > 0 and len(env.map.fruit_instances()) > 0
    # Issue 35, item 10: once terminated or truncated the episode is over (Gymnasium's rule), and
    # None is no action.
    assert terminated or truncated
    with pytest.raises(RuntimeError, match="call reset"):
        env.step("planner")
    env.reset()
    with pytest.raises(TypeError, match="None"):
        env.step(None)


def test_candidates_poses_and_errors():
    env = fruitcover.Environment(scenario="paper-1", planner="global", budget=60, seed=4, images=False)
    _, info = env.reset()
    candidates = info["candidates"]
    assert candidates and {"pose", "target", "kind", "gain", "cost", "utility"} <= set(candidates[0])
    assert candidates[0]["pose"].shape == (4, 4)
    _, reward, _, _, info = env.step(0)
    assert info["moved"], info["message"]
    np.testing.assert_allclose(env._observation()["pose"][:3, 3], candidates[0]["pose"][:3, 3], atol=1e-6)
    assert reward == pytest.approx(info["reward"])
    env.reset()  # paper-1's fruits are all detected within a few views: the episode may be over
    # A pose the arm cannot reach: refused, nothing changes.
    far = np.eye(4)
    far[:3, 3] = [5.0, 5.0, 5.0]
    before = env.plan_duration
    _, reward, _, _, info = env.step(far)
    assert not info["moved"] and info["message"] and reward == 0.0 and env.plan_duration == before
    with pytest.raises(fruitcover.InputError, match="candidate 99999"):
        env.step(99999)
    with pytest.raises(ValueError, match="candidate -1"):
        env.step(-1)
    with pytest.raises(TypeError, match="action"):
        env.step(1.5)
    with pytest.raises(fruitcover.InputError, match="happiness"):
        fruitcover.Environment(scenario="paper-1", reward="happiness")
    # Every check a trial makes, as `run --check` does: a rail that passes far from the plants.
    with pytest.raises(fruitcover.InputError, match="robot.rail_start: the rail passes"):
        fruitcover.Environment(scenario="row-12", set=["robot.rail_start=[0, 1000, 0.1]"])


def test_same_seed_same_episode():
    def episode(seed):
        env = fruitcover.Environment(scenario="paper-1", planner="global", budget=20, seed=seed, images=False)
        env.reset()
        rewards = []
        for _ in range(3):
            _, reward, terminated, truncated, _ = env.step(0)
            rewards.append(reward)
            if terminated or truncated:
                break
        return rewards, env.metrics()
    first, second, other = episode(5), episode(5), episode(6)
    assert first == second
    assert other != first


def rss_mb():
    with open("/proc/self/statm") as statm:
        return int(statm.read().split()[1]) * 4096 / 1e6


def test_no_leak_across_a_thousand_steps():
    # A tiny camera keeps 1,000 real steps (plan, move, render, insert, evaluate) short; going back
    # and forth between two views keeps the map from growing, so memory must stay flat.
    env = fruitcover.Environment(scenario="paper-1", planner="global", budget=1e6, seed=1, set=SMALL_CAMERA,
                                 candidates=False)
    observation, _ = env.reset()
    start = observation["pose"]
    other = start.copy()
    other[:3, 3] += start[:3, :3] @ np.array([0.0, 0.03, 0.0])
    memory = []
    for i in range(1000):
        observation, _, _, _, info = env.step(other if i % 2 == 0 else start)
        assert info["moved"], info["message"]
        assert observation["color"].shape == (60, 80, 3)
        if i in (200, 999):
            memory.append(rss_mb())
    assert memory[1] - memory[0] < 10.0, f"RSS grew from {memory[0]:.1f} to {memory[1]:.1f} MB over 800 steps"


def test_trials_in_one_process_do_not_depend_on_what_ran_before(tmp_path, cli):
    # Motion planning draws from generators seeded per query: a trial run after others in the same
    # process gives the metrics.csv it gives alone (a bug once: OMPL's global seed takes only once).
    fruitcover.run_trial(scenario="paper-2", planner="combined", budget=20, seed=9)
    fruitcover.run_trial(scenario="paper-1", planner="global", budget=25, seed=7, out=str(tmp_path / "second"))
    fruitcover.run_trial(scenario="paper-1", planner="global", budget=25, seed=7, out=str(tmp_path / "third"))
    assert (tmp_path / "second" / "metrics.csv").read_bytes() == (tmp_path / "third" / "metrics.csv").read_bytes()
    subprocess.run([cli, "-q", "run", "--scenario", "paper-1", "--planner", "global", "--budget", "25", "--seed", "7",
                    "--out", str(tmp_path / "alone")], check=True, stdout=subprocess.DEVNULL)
    assert (tmp_path / "third" / "metrics.csv").read_bytes() == (tmp_path / "alone" / "metrics.csv").read_bytes()


def test_seeds_past_the_declared_range_are_refused_as_on_the_command_line():
    # 2**62 + 1 is 2**62 as a double: the range check compares integers as integers.
    with pytest.raises(fruitcover.InputError, match=r"trial.seed: expected a whole number in \[0, 4611686018427387904\], got 4611686018427387905"):
        fruitcover.run_trial(scenario="paper-1", seed=2**62 + 1, budget=1)
    with pytest.raises(fruitcover.InputError, match=r"trial.seed"):
        fruitcover.run_trial(scenario="paper-1", set=["trial.seed=4611686018427387905"], budget=1)


def test_recursive_yaml_aliases_are_refused_not_a_crash(tmp_path):
    # Issue 35, item 1: `a: &x [*x]` crashed every YAML reader (SIGSEGV).
    with pytest.raises(ValueError, match="nested deeper than"):
        fruitcover.run_trial(scenario="paper-1", budget=1, set=["trial.budget=&x [*x]"])
    config = tmp_path / "map.yaml"
    config.write_text("a: &x [*x]\n")
    with pytest.raises(ValueError, match="map.yaml"):
        fruitcover.RoiMap(config=str(config))
