"""Strict actions and episode rules (env/src/actions.rs, shared with the trainer), and
config values that mean nothing: each bad input is an error that names what is wrong."""

import math

import numpy as np
import pytest

import wakesteer
from wakesteer.gym import FarmEnv


def good(env, value=0.1):
    return {a: np.array([value], np.float32) for a in env.possible_agents}


@pytest.fixture
def env(small_config):
    e = wakesteer.ParallelEnv(small_config)
    e.reset(seed=0)
    return e


@pytest.mark.parametrize("bad, match", [
    (float("nan"), "wt1.*NaN"),
    (float("inf"), "wt1.*inf"),
    (-float("inf"), "wt1.*-inf"),
    (None, "wt1 is None"),
    ("left", "wt1"),
    (np.zeros(3, np.float32), r"wt1 has shape \(3,\)"),
    (np.zeros((2, 2), np.float32), r"wt1 has shape \(2, 2\)"),
    (np.zeros(0, np.float32), r"wt1 has shape \(0,\)"),
])
def test_a_bad_action_is_a_value_error_naming_the_agent(env, bad, match):
    acts = good(env)
    acts["wt1"] = bad
    with pytest.raises(ValueError, match=match):
        env.step(acts)
    # Refused before stepping: the episode goes on as if nothing happened.
    assert env._env.steps == 0
    env.step(good(env))


def test_missing_unknown_and_non_dict_actions(env):
    acts = good(env)
    del acts["wt2"]
    with pytest.raises(ValueError, match=r"no action for agent\(s\) \['wt2'\]"):
        env.step(acts)
    acts = good(env)
    acts["wt9"] = np.zeros(1, np.float32)
    with pytest.raises(ValueError, match=r"unknown agent\(s\) \['wt9'\]"):
        env.step(acts)
    with pytest.raises(ValueError, match="must be a dict"):
        env.step([0.0, 0.0, 0.0])


def test_out_of_range_finite_actions_are_clamped_like_the_action_space_says(small_config):
    a, b = wakesteer.ParallelEnv(small_config), wakesteer.ParallelEnv(small_config)
    a.reset(seed=2)
    b.reset(seed=2)
    for _ in range(3):
        oa, ra, *_ = a.step({k: np.array([v]) for k, v in zip(a.possible_agents, (7.0, -1e300, 0.5))})
        ob, rb, *_ = b.step({k: np.array([v]) for k, v in zip(b.possible_agents, (1.0, -1.0, 0.5))})
        assert all(np.array_equal(oa[k], ob[k]) for k in oa) and ra == rb
    # A scalar is one action too.
    a.step({k: 0.0 for k in a.possible_agents})


def test_step_before_reset_and_after_truncation_are_runtime_errors(small_config):
    env = wakesteer.ParallelEnv(small_config)
    with pytest.raises(RuntimeError, match="before reset"):
        env.step(good(env))
    env.reset(seed=0)
    for _ in range(6):
        *_, trunc, _ = env.step(good(env))
    assert all(trunc.values()) and env.agents == []
    with pytest.raises(RuntimeError, match="after the episode ended.*6 steps"):
        env.step(good(env))
    env.reset(seed=0)
    env.step(good(env))


def test_a_box_outside_the_pool_is_a_value_error_and_info_names_the_box_used(small_config):
    env = wakesteer.ParallelEnv(small_config)  # a pool of 2
    for bad in (2, 99, -1, 1.5, "0", True):
        with pytest.raises(ValueError, match="box"):
            env.reset(options={"box": bad})
    _, infos = env.reset(options={"box": 1})
    assert infos["wt0"]["box"] == 1
    *_, infos = env.step(good(env))
    assert infos["wt2"]["box"] == 1


def test_the_gymnasium_wrapper_refuses_the_same(small_config):
    env = FarmEnv(small_config)
    with pytest.raises(RuntimeError, match="before reset"):
        env.step(np.zeros(3, np.float32))
    env.reset(seed=1)
    for bad, match in [(np.zeros(4), r"shape \(4,\)"), (np.zeros(2), r"shape \(2,\)"),
                       (np.zeros((3, 1)), r"shape \(3, 1\)"), (None, "None"),
                       (np.array([0.0, np.nan, 0.0]), "agent 1.*NaN")]:
        with pytest.raises(ValueError, match=match):
            env.step(bad)
    for _ in range(6):
        env.step(np.zeros(3, np.float32))
    with pytest.raises(RuntimeError, match="ended"):
        env.step(np.zeros(3, np.float32))


@pytest.mark.parametrize("key, value, match", [
    ("delta_max", math.nan, "env.delta_max"),
    ("delta_max", -5.0, "env.delta_max"),
    ("reset_interval", 0, "env.reset_interval"),
    ("sac.gamma", 1.5, "sac.gamma"),
    ("total_steps", 0, "train.total_steps"),
    ("ti", -0.1, "env.ti"),
    ("tii", 0.05, "tii"),
])
def test_config_values_that_mean_nothing_are_value_errors(small_config, key, value, match):
    with pytest.raises(ValueError, match=match):
        wakesteer.ParallelEnv(small_config, **{key: value})


def test_nested_keys_are_overridable_by_dict_or_dotted_name(small_config):
    a = wakesteer.ParallelEnv(small_config, wake={"deflection": "jimenez"})
    b = wakesteer.ParallelEnv(small_config, **{"env.wake.deflection": "jimenez"})
    c = wakesteer.ParallelEnv(small_config, **{"wake.superposition": "squared"})
    for e in (a, b):
        assert 'deflection = "jimenez"' in e.config_toml
    assert 'superposition = "squared"' in c.config_toml and 'deflection = "jimenez"' not in c.config_toml
    # Keys left out of the saved config at their defaults are found too.
    d = wakesteer.ParallelEnv(small_config, penalty_scale=0.01)
    assert "penalty_scale = 0.01" in d.config_toml
    with pytest.raises(ValueError, match="deflexion"):
        wakesteer.ParallelEnv(small_config, wake={"deflexion": "jimenez"})
    with pytest.raises(ValueError, match="magic|deflection"):
        wakesteer.ParallelEnv(small_config, **{"env.wake.deflection": "magic"})
