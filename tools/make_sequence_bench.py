#!/usr/bin/env python3
"""A sequence benchmark shot on standard output: FRAMES frames of SPHERES moving spheres.

  tools/make_sequence_bench.py FRAMES [SPHERES] [--files DIR]

Every frame has the same content shape (the issue 10 memory study: peak memory must not grow with
the number of frames): SPHERES spheres on a grid, each moving along its own line, exporter style
(Shutter f f+0.5 with MotionBegin [f f+1]), a shadowed spot light and a floor, 160x90 pixels.
With --files DIR it writes one file per frame (DIR/shot.0001.rib ...) instead.
"""
import math
import os
import sys


def frame(f, spheres, out):
    w = out.write
    w('FrameBegin %d\nDisplay "bench.%04d.exr" "file" "rgba"\n' % (f, f))
    w('Format 160 90 1\nPixelSamples 2 2\nShutter %d %g\n' % (f, f + 0.5))
    w('Projection "perspective" "fov" [40]\nRotate -30 1 0 0\nTranslate 0 -6 14\nWorldBegin\n')
    w('LightSource "ambientlight" 1 "intensity" [0.2]\n')
    w('LightSource "distantlight" 2 "from" [1 4 -2] "to" [0 0 0] "intensity" [0.9]\n')
    w('Surface "plastic"\nPolygon "P" [-12 0 -12  12 0 -12  12 0 12  -12 0 12]\n')
    n = int(math.ceil(math.sqrt(spheres)))
    for i in range(spheres):
        x, z = (i % n) / n * 20 - 10, (i // n) / n * 20 - 10
        a = 0.7 * f + i
        p0 = (x + 0.4 * math.cos(a), 0.3, z + 0.4 * math.sin(a))
        p1 = (x + 0.4 * math.cos(a + 0.7), 0.3, z + 0.4 * math.sin(a + 0.7))
        w('AttributeBegin\nColor [%.2f %.2f 0.5]\nMotionBegin [%d %d]\n' % (
            (i % 7) / 7, (i % 5) / 5, f, f + 1))
        w('Translate %.4f %.4f %.4f\nTranslate %.4f %.4f %.4f\nMotionEnd\n' % (p0 + p1))
        w('Sphere 0.25 -0.25 0.25 360\nAttributeEnd\n')
    w('WorldEnd\nFrameEnd\n')


def main():
    args = sys.argv[1:]
    files = None
    if "--files" in args:
        files = args[args.index("--files") + 1]
        del args[args.index("--files"):args.index("--files") + 2]
    if not args:
        sys.exit(__doc__)
    frames = int(args[0])
    spheres = int(args[1]) if len(args) > 1 else 1000
    if files:
        os.makedirs(files, exist_ok=True)
        for f in range(1, frames + 1):
            with open(os.path.join(files, "shot.%04d.rib" % f), "w") as out:
                frame(f, spheres, out)
    else:
        for f in range(1, frames + 1):
            frame(f, spheres, sys.stdout)


if __name__ == "__main__":
    main()
