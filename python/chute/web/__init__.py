"""chute-web: a browser dashboard of chuted, on the client side of the
package (it imports nothing of chute.analysis).

    PYTHONPATH=python:build/python /usr/bin/python3 -m chute.web [--commands tcp://127.0.0.1:5555]

prints a URL with a random token (as Jupyter does); open it to watch the
server's runs (phase, flow state, tilt, progress) and one run live: its
depth profiles (v_x, phi, T_x, -sigma_xz/sigma_zz against z), kinetic
energy, mean velocity and tilt against time, the commands applied and its
warnings, with controls for tilt (at once or as a ramp), pause, resume,
checkpoint and stop. README.md beside this file has the details: what it
refuses, how it keeps up, how the page is built.

Modules: app (HTTP routes, the WebSocket, commands), guard (token, origin,
rates), hub (the watched runs' latest messages and history), outbox (one
browser's bounded backlog), upstream (chuted: commands on a thread, the
stream on the event loop), frames (messages as the page's JSON), escape
(log lines as chuted's), __main__ (the command line). The page's source is
in page/ (built into <build>/python/chute/web/static).
"""
