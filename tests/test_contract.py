"""The env's contract is declared once (mr_suspension_env/contract.py) and everything follows it."""

from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

import mr_suspension_env  # noqa: F401  (registers the env)
from agents.base import DEFAULT_OBSERVATION, Controller
from mr_suspension_env import contract, kernel
from mr_suspension_env.contract import Channel, RewardTerm
from mr_suspension_env.vector_env import MRQuarterCarVectorEnv

ROOT = Path(__file__).resolve().parents[1]
ALL_OPTIONS = {"full_state": True, "damper_force": True, "preview_steps": 2}


def test_readme_tables_are_the_contract():
    text = (ROOT / "docs" / "results" / "env_contract.md").read_text()
    assert text.split("\n", 2)[2] == contract.markdown()  # after the stamp line and a blank line


def test_env_docstring_holds_the_contract_tables():
    from mr_suspension_env.env import MRQuarterCarEnv

    for line in contract.markdown().splitlines():
        assert line in MRQuarterCarEnv.__doc__


@pytest.mark.parametrize("damper", ["mr", "passive"])
def test_spaces_and_names_follow_the_channel_table(damper):
    env = gym.make("MRQuarterCar-v0", config={"damper": damper, "observation": ALL_OPTIONS})
    car = env.unwrapped._batch.car
    names = env.unwrapped.observation_names
    assert names == contract.observation_names(env.unwrapped.config["observation"])
    assert names[: len(contract.OBSERVATION_CHANNELS)] == tuple(c.name for c in contract.OBSERVATION_CHANNELS)
    assert names[-2:] == ("road_preview_1", "road_preview_2")
    for i, c in enumerate(contract.OBSERVATION_CHANNELS):
        lo, hi = contract.channel_bounds(c, car)
        assert env.observation_space.low[i] == np.float32(lo) and env.observation_space.high[i] == np.float32(hi), c
    env.reset(seed=0)
    obs = env.step(np.array([1.0], np.float32))[0]
    rec = env.unwrapped._batch.record[0, 0]
    for i, c in enumerate(contract.OBSERVATION_CHANNELS):  # each entry reads its declared source
        want = env.unwrapped._batch.road_buf[0, env.unwrapped._batch.offsets[0]] if c.source == "road" \
            else rec[kernel.OUTPUT_INDEX[c.source]]
        assert obs[i] == np.float32(want), c.name
    env.close()


def test_info_of_both_envs_follows_the_tables():
    env = gym.make("MRQuarterCar-v0")
    env.reset(seed=0)
    info = env.step(np.array([0.5], np.float32))[4]
    rec = env.unwrapped._batch.record[0, 0]
    venv = MRQuarterCarVectorEnv(2)
    venv.reset(seed=0)
    vinfo = venv.step(np.full((2, 1), 0.5, np.float32))[4]
    for name in contract.INFO_CHANNELS:
        assert info[name] == rec[kernel.OUTPUT_INDEX[name]]
        assert vinfo[name].shape == (2,)
    terms = [t.name for t in contract.REWARD_TERMS]
    assert list(info["reward_terms"]) == terms  # the vector env's: each with its mask, as Gymnasium lays it out
    assert [k for k in vinfo["reward_terms"] if not k.startswith("_")] == terms
    assert all(vinfo["reward_terms"]["_" + t].all() for t in terms)
    assert set(info) == {*contract.INFO_CHANNELS, "voltage", "time", "reward_terms"}
    env.close()
    venv.close()


def test_agents_default_observation_is_the_sensor_channels():
    assert DEFAULT_OBSERVATION == contract.sensor_channels()
    with pytest.raises(TypeError, match="sws_speed"):
        type("Typo", (Controller,), {"uses": ("v_body", "sws_speed")})


def test_a_new_reward_term_and_observation_channel_are_one_entry_each(monkeypatch):
    # A fourth term (wheel acceleration) and a new entry (the tire load), each only declared.
    term = RewardTerm("wheel", "wheel hop", "a_wheel", "a_ref", 0.5, "(a_W / a_ref)²")
    channel = Channel("dtl", "dynamic tire load", "N", 1e6, "dtl", "full_state")
    monkeypatch.setattr(contract, "REWARD_TERMS", (*contract.REWARD_TERMS, term))
    channels = contract.OBSERVATION_CHANNELS
    monkeypatch.setattr(contract, "OBSERVATION_CHANNELS", (*channels[:-1], channel, channels[-1]))  # before x_road
    env = gym.make("MRQuarterCar-v0", config={"observation": {"full_state": True}})
    assert env.unwrapped.observation_names[-2:] == ("dtl", "x_road")
    env.reset(seed=0)
    obs, reward, _, _, info = env.step(np.array([1.0], np.float32))
    assert obs[-2] == np.float32(info["dtl"])
    a_w = env.unwrapped._batch.record[0, 0, kernel.OUTPUT_INDEX["a_wheel"]]
    assert info["reward_terms"]["wheel"] == pytest.approx(a_w**2)
    w = env.unwrapped.config["reward"]["weights"]
    assert w["wheel"] == 0.5
    assert reward == pytest.approx(-sum(w[k] * v for k, v in info["reward_terms"].items()), rel=1e-12)
    env.close()


def test_a_road_channel_before_a_record_channel_is_refused(monkeypatch):
    channels = contract.OBSERVATION_CHANNELS
    monkeypatch.setattr(contract, "OBSERVATION_CHANNELS", (channels[-1], *channels[:-1]))
    with pytest.raises(ValueError, match="road channels must follow"):
        gym.make("MRQuarterCar-v0")
