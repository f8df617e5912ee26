#!/usr/bin/env python3
"""A world for qcm in another process: a room with a heater, over the JSON-lines protocol of
the qcm-process crate (standard library only).

The room loses heat toward the outside (8 C); the heater, when on, warms it by 0.5 C per step
more than that loss below 30 C. A window opens when the room is warmer than 24 C and cools it
twice as fast. Observed: `temp` (C) and `window` (1 when open). Action: `heater` (0 off, + on).
"""
import json
import sys

OUTSIDE_C = 8.0


def send(message):
    sys.stdout.write(json.dumps(message) + "\n")
    sys.stdout.flush()


def main():
    temp = 15.0
    send({"observed": ["temp", "window"], "actions": [{"name": "heater", "signs": "0+"}], "step_s": 1.0})
    window = 1.0 if temp > 24.0 else 0.0
    send({"values": [temp, window], "done": False})
    for line in sys.stdin:
        request = json.loads(line)
        if request.get("quit"):
            return
        if request.get("reset"):
            temp = 15.0
        else:
            heater = (request.get("act") or [None])[0]
            loss = 0.05 * (temp - OUTSIDE_C) * (2.0 if window else 1.0)
            gain = 0.5 + loss if heater == "+" and temp < 30.0 else 0.0
            temp += gain - loss
        window = 1.0 if temp > 24.0 else 0.0
        send({"values": [temp, window], "done": False})


if __name__ == "__main__":
    main()
