"""Saving and loading :class:`microbot_locomotion.ContextualPPO`: one JSON document (the compiled core's
state, the counters, the spaces' bounds), written atomically, as a ``.zip`` holding
``contextual.json`` or as the JSON itself."""

from __future__ import annotations

import json
import os
import zipfile

import numpy as np

from . import _core, _habits

FORMAT = "microbot ContextualPPO v1"
MEMBER = "contextual.json"  # the one member of a saved .zip


def save(agent, path):
    """Write ``agent`` to ``path`` (see :meth:`microbot_locomotion.ContextualPPO.save`)."""
    if not isinstance(path, (str, os.PathLike)):
        raise TypeError(f"path: expected a path, got {type(path).__name__} {path!r}")
    path = os.fspath(path)
    if not os.path.splitext(path)[1]:
        path += ".zip"
    doc = {
        "format": FORMAT,
        "core": json.loads(agent._core.state_json()),
        "sees": agent._sees if isinstance(agent._sees, str) else None,
        "oracle": agent._told is not None,
        "seed": agent.seed,
        "num_timesteps": agent.num_timesteps,
        "detections": agent.detections,
        "action_low": agent._low.tolist(),
        "action_high": agent._high.tolist(),
        "action_shape": list(agent._act_shape),
        "observation_shape": list(agent._obs_shape),
    }
    tmp = f"{path}.tmp{os.getpid()}"
    text = json.dumps(doc)
    if path.endswith(".zip"):
        with zipfile.ZipFile(tmp, "w", zipfile.ZIP_DEFLATED) as z:
            z.writestr(MEMBER, text)
    else:
        with open(tmp, "w") as f:
            f.write(text)
    os.replace(tmp, path)



def load(cls, path, env=None, sees=None, told=None):
    """An agent of class ``cls`` read from ``path`` (see :meth:`microbot_locomotion.ContextualPPO.load`)."""
    if not isinstance(path, (str, os.PathLike)):
        raise TypeError(f"path: expected a path, got {type(path).__name__} {path!r}")
    path = os.fspath(path)
    if not os.path.exists(path) and os.path.exists(path + ".zip"):
        path += ".zip"
    try:
        if zipfile.is_zipfile(path):
            with zipfile.ZipFile(path) as z:
                doc = json.loads(z.read(MEMBER).decode())
        else:
            with open(path) as f:
                doc = json.load(f)
    except (OSError, KeyError, UnicodeDecodeError, json.JSONDecodeError, zipfile.BadZipFile) as e:
        raise ValueError(f"path: not a saved ContextualPPO ({e})") from None
    if not isinstance(doc, dict) or doc.get("format") != FORMAT:
        raise ValueError(f"path: not a saved ContextualPPO (format {FORMAT!r} expected)")
    try:
        core = _core.Contextual.from_state(json.dumps(doc["core"]))
        spec, oracle, seen = doc["core"]["spec"], bool(doc["oracle"]), doc["sees"]
        seed, steps, detections = int(doc["seed"]), int(doc["num_timesteps"]), list(doc["detections"])
        n_steps = int(spec["switching"]["update_every"])
    except (KeyError, TypeError) as e:
        raise ValueError(f"path: not a saved ContextualPPO (missing or malformed {e})") from None
    agent = cls.__new__(cls)
    if env is not None:
        if agent._bind(env) != (spec["obs_dim"], spec["act_dim"]):
            raise ValueError("env: its spaces differ in size from the saved agent's")
    elif "action_low" in doc:
        agent.env = agent._env = agent._vec_env = None
        agent._n_obs = int(spec["obs_dim"])
        agent._obs_shape = tuple(doc.get("observation_shape", [agent._n_obs]))
        agent._low = np.asarray(doc["action_low"], np.float32)
        agent._high = np.asarray(doc["action_high"], np.float32)
        agent._act_shape = tuple(doc["action_shape"])
    else:
        raise ValueError("env: this file predates env-less loading; pass the environment")
    if oracle != (told is not None):
        raise ValueError("told: pass the oracle's told callable (and only for an oracle)")
    if (seen is None) != (sees is not None):
        raise ValueError("sees: pass the callable the saved agent used (and only then)")
    agent.seed, agent._told, agent._sees = seed, told, seen if seen is not None else sees
    agent.verbose, agent.n_steps = 0, n_steps
    agent._lr = _habits.schedule("learning_rate", spec["ppo"].get("learning_rate", 3e-4))
    agent._init(core)
    agent._last_lr = agent._lr(1.0)
    agent.num_timesteps, agent.detections = steps, detections
    return agent
