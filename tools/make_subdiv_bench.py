#!/usr/bin/env python3
"""Writes scenes/bench/subdiv_torus.rib: a 100 x 100 quad torus (10,000 faces) as one
Catmull-Clark SubdivisionMesh, for the micropolygons-per-second benchmark."""
import math
import os

n = m = 100
R, r = 1.0, 0.4
P, faces = [], []
for j in range(m):
    for i in range(n):
        u, v = 2 * math.pi * i / n, 2 * math.pi * j / m
        # A bumpy torus, so the limit surface is not trivially smooth.
        rr = r * (1 + 0.15 * math.sin(5 * u) * math.cos(3 * v))
        P.append(((R + rr * math.cos(v)) * math.cos(u), (R + rr * math.cos(v)) * math.sin(u), rr * math.sin(v)))
        faces.append((j * n + i, j * n + (i + 1) % n, ((j + 1) % m) * n + (i + 1) % n, ((j + 1) % m) * n + i))
out = ["# 10,000-face Catmull-Clark torus (tools/make_subdiv_bench.py)", "Format 960 540 1", "PixelSamples 4 4",
       "ShadingRate 1", "Display \"subdiv_torus.png\" \"png\" \"rgba\"", "Projection \"perspective\" \"fov\" 35",
       "Translate 0 0 4.2", "Rotate -55 1 0 0", "WorldBegin",
       "LightSource \"distantlight\" 1 \"from\" [-2 3 -3] \"to\" [0 0 0]",
       "LightSource \"ambientlight\" 2 \"intensity\" 0.1", "Color [0.8 0.55 0.3]", "Surface \"plastic\"",
       "SubdivisionMesh \"catmull-clark\" [%s]" % " ".join("4" for _ in faces),
       "[%s]" % " ".join("%d %d %d %d" % f for f in faces),
       "\"P\" [%s]" % " ".join("%.5f %.5f %.5f" % p for p in P), "WorldEnd"]
path = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "scenes", "bench", "subdiv_torus.rib")
with open(path, "w") as f:
    f.write("\n".join(out) + "\n")
