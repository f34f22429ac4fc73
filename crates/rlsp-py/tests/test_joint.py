"""Several observations: rlsp.JointProblem (theta_frame shared, a task per
person)."""

from pathlib import Path

import numpy as np
import pytest

import rlsp

PROBLEMS = Path(__file__).resolve().parents[3] / "problems"


def test_the_joint_gradient_equals_central_differences():
    p = rlsp.Problem.by_name("room/default")
    q = rlsp.Problem.from_file(PROBLEMS / "room-default.toml")
    jp = rlsp.JointProblem([p, q])
    assert len(jp) == 2
    f = len(jp.feature_names)
    frame = np.array([-0.3, 0.1, 0.4, 0.2])[:f]
    tasks = np.array([[0.2, 0.0, -0.1, 0.3], [0.0, 0.5, 0.0, -0.2]])[:, :f]
    log_p, (g_frame, g_task) = jp.log_likelihood_gradient(frame, tasks)
    assert g_frame.shape == (f,) and g_task.shape == (2, f)
    eps = 1e-5
    for i in range(f):
        up, down = frame.copy(), frame.copy()
        up[i] += eps
        down[i] -= eps
        fd = (jp.log_likelihood_gradient(up, tasks)[0] - jp.log_likelihood_gradient(down, tasks)[0]) / (2 * eps)
        assert abs(fd - g_frame[i]) < 1e-6
    # Each task's gradient is its own observation's at frame + task.
    own = p.log_likelihood_gradient(frame + tasks[0])
    np.testing.assert_allclose(g_task[0], own[1], rtol=1e-12, atol=1e-12)
    assert log_p == pytest.approx(own[0] + q.log_likelihood(frame + tasks[1]), abs=1e-12)


def test_one_problem_pooled_is_todays_rlsp():
    p = rlsp.Problem.by_name("room/default")
    r = rlsp.JointProblem([p], task_prior="shared").infer()
    np.testing.assert_array_equal(r.theta_frame, p.infer().theta)
    assert r.theta_task.shape == (1, len(p.feature_names))
    assert not r.theta_task.any()


def test_a_file_of_several_observations():
    path = PROBLEMS / "room-two-doors.toml"
    jp = rlsp.JointProblem.from_file(path)
    assert len(jp) == 2
    np.testing.assert_array_equal(jp.theta_frame_true, [-1.0, 0, 0, 0, 0])
    r = jp.infer()
    assert r.theta_task.shape == (2, 5) and r.converged
    # Each door is its person's task; the vase is everyone's.
    assert r.theta_frame[0] < -0.1
    assert r.theta_task[0, 2] > 0.5 and r.theta_task[1, 3] > 0.5
    frame = jp.evaluate(method="rlsp", combine="frame").score
    additive = jp.evaluate(method="rlsp").score
    assert frame > 0.99 and additive < 0.7
    # The robot's problem alone is the file's last observation.
    alone = rlsp.Problem.from_file(path)
    assert alone.evaluate(method="rlsp").score < 0.7


def test_a_joint_problem_pickles():
    import pickle

    p = rlsp.Problem.by_name("room/default")
    for jp in (
        rlsp.JointProblem([p, p], task_prior="gaussian", task_prior_std=0.7),
        rlsp.JointProblem.from_file(PROBLEMS / "room-two-errands.toml"),
    ):
        back = pickle.loads(pickle.dumps(jp))
        assert len(back) == len(jp)
        np.testing.assert_array_equal(back.infer().theta_frame, jp.infer().theta_frame)


def test_the_frame_combination_on_copies():
    # A joint problem of the room/default observation twice: the frame
    # learns the vase; a single copy's frame combination scores as well.
    p = rlsp.Problem.by_name("room/default")
    jp = rlsp.JointProblem([p, p])
    r = jp.infer()
    assert r.theta_frame[0] < 0
    e = jp.evaluate(method="rlsp", combine="frame", theta_true=p.theta_true)
    assert e.score > 0.99
    assert jp.evaluate(method="spec").score < 0.5


def test_bad_input_is_an_rlsp_error():
    p = rlsp.Problem.by_name("room/default")
    a = rlsp.Problem.by_name("apples/default")
    with pytest.raises(rlsp.RlspError, match="observation 1"):
        rlsp.JointProblem([p, a])
    with pytest.raises(rlsp.RlspError, match="number of observations"):
        rlsp.JointProblem([])
    with pytest.raises(rlsp.RlspError, match="task_prior"):
        rlsp.JointProblem([p], task_prior="sparse")
    jp = rlsp.JointProblem([p])
    with pytest.raises(rlsp.RlspError):
        jp.log_likelihood_gradient(np.zeros(3), np.zeros((1, 4)))
    with pytest.raises(rlsp.RlspError, match="shape"):
        jp.log_likelihood_gradient(np.zeros(4), np.zeros(4))
    with pytest.raises(rlsp.RlspError, match="laplace"):
        jp.infer(inference="laplace")
    assert rlsp.JointProblem([p], task_prior="gaussian").infer(inference="laplace").converged
    with pytest.raises(rlsp.ProblemFileError, match="observation 1"):
        text = (PROBLEMS / "room-two-doors.toml").read_text()
        i = text.rindex("horizon = 12")
        rlsp.JointProblem.from_toml(text[:i] + "horizon = 1" + text[i + 12 :], "x.toml")


def test_a_joint_inference_pickles_and_reads():
    import pickle

    jp = rlsp.JointProblem.from_file(PROBLEMS / "room-two-errands.toml")
    result = jp.infer(steps=50, learning_rate=0.05, tolerance=1e-9)
    assert result.steps == 50
    back = pickle.loads(pickle.dumps(result))
    np.testing.assert_array_equal(back.theta_frame, result.theta_frame)
    np.testing.assert_array_equal(back.theta_task, result.theta_task)
    assert (back.method, back.steps, back.converged) == (result.method, result.steps, result.converged)
    assert repr(back).startswith('JointInference(method="gradient-ascent", steps=50, converged=False, theta_frame=array(['), repr(back)


def test_a_joint_problem_takes_the_options_a_problem_takes():
    jp = rlsp.JointProblem.from_file(PROBLEMS / "room-two-errands.toml")
    # The samplers' settings reach NUTS: a short chain is reported as such.
    nuts = jp.infer(inference="nuts", draws=20, tune=20, chains=1, seed=3)
    assert nuts.method == "nuts" and nuts.steps is None
    again = jp.infer(inference="nuts", draws=20, tune=20, chains=1, seed=3)
    np.testing.assert_array_equal(nuts.theta_frame, again.theta_frame)
    other = jp.infer(inference="nuts", draws=20, tune=20, chains=1, seed=4)
    assert not np.array_equal(nuts.theta_frame, other.theta_frame)
    # The robot's horizon is the evaluation's: its trajectory has that many states.
    short = jp.evaluate(method="spec", robot_horizon=5)
    assert len(short.trajectory_states) == 5
    assert len(jp.evaluate(method="spec").trajectory_states) == 20
    with pytest.raises(rlsp.InvalidInputError) as info:
        jp.evaluate(method="spec", robot_temperature=-1.0)
    assert info.value.option == "robot_temperature"


def test_the_frame_prior_is_prior_std_as_everywhere_and_frame_prior_std_still_works():
    p = rlsp.Problem.by_name("room/default")
    new = rlsp.JointProblem([p, p], prior_std=0.3).infer().theta_frame
    old = rlsp.JointProblem([p, p], frame_prior_std=0.3).infer().theta_frame
    np.testing.assert_array_equal(new, old)
    assert not np.array_equal(new, rlsp.JointProblem([p, p]).infer().theta_frame)
    with pytest.raises(rlsp.InvalidInputError, match="prior_std= must be given once") as info:
        rlsp.JointProblem([p], prior_std=0.3, frame_prior_std=0.3)
    assert info.value.option == "prior_std"
    with pytest.raises(rlsp.InvalidInputError) as info:
        rlsp.JointProblem([p], prior_std="wide")
    assert info.value.option == "prior_std"
    loaded = rlsp.JointProblem.from_file(PROBLEMS / "room-two-errands.toml", prior_std=0.3)
    np.testing.assert_array_equal(
        loaded.infer().theta_frame,
        rlsp.JointProblem.from_file(PROBLEMS / "room-two-errands.toml", frame_prior_std=0.3).infer().theta_frame,
    )


@pytest.mark.parametrize("steps", [-1, 2**64, "many"])
def test_a_result_rebuilt_with_a_bad_count_names_the_field(steps):
    r = rlsp.JointProblem([rlsp.Problem.by_name("room/default")]).infer(steps=3)
    with pytest.raises(rlsp.InvalidInputError, match="steps") as info:
        rlsp.JointInference(r.theta_frame, r.theta_task, r.theta_person, r.method, steps, r.converged)
    assert info.value.option == "steps"
