#!/usr/bin/env python3
"""Any Gymnasium environment with a Box observation and a Discrete action space, as a qcm world
over the JSON-lines protocol of qcm-process. Not run in CI (it needs `pip install gymnasium`).

Usage in a scenario: process: (command: ["python3", "gymnasium_adapter.py", "CartPole-v1"]).
Observed variables are named obs_0, obs_1, ...; the one action `act` maps the signs
-, 0, + to discrete actions 0, 1, 2 (clipped to the environment's number of actions).
"""
import json
import sys

import gymnasium as gym


def send(message):
    sys.stdout.write(json.dumps(message) + "\n")
    sys.stdout.flush()


def main():
    env = gym.make(sys.argv[1] if len(sys.argv) > 1 else "CartPole-v1")
    obs, _ = env.reset(seed=0)
    n = env.action_space.n
    signs = "-0+"[: max(1, min(3, n))]
    send({"observed": [f"obs_{i}" for i in range(len(obs))], "actions": [{"name": "act", "signs": signs}], "step_s": 1.0})
    send({"values": [float(x) for x in obs], "done": False})
    for line in sys.stdin:
        request = json.loads(line)
        if request.get("quit"):
            return
        if request.get("reset"):
            obs, _ = env.reset()
            done = False
        else:
            sign = (request.get("act") or [None])[0]
            action = min(n - 1, {"-": 0, "0": 1, "+": 2}.get(sign, 1 if n > 1 else 0))
            obs, _, terminated, truncated, _ = env.step(action)
            done = terminated or truncated
        send({"values": [float(x) for x in obs], "done": bool(done)})


if __name__ == "__main__":
    main()
