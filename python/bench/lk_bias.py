"""PyrLK's bias on event images: a textured plane translating at a known speed.

A band-limited random texture (log intensity) moves by a known displacement per slice. Each
pixel emits an event whenever its log intensity has moved by the contrast threshold from its
last event's level, as an ideal event camera would; a slice's events become a count image as
evalt's accumulator makes it. PyrLK then tracks corners between consecutive slices, and the
displacement's component along the motion is compared with the truth.

The motion is an exact sub-pixel shift (the texture is periodic and shifted by its Fourier
phase), so the only errors are those of the events and the tracker. Usage:

    PYTHONPATH=build/release/python python3 python/bench/lk_bias.py [--seed N] [--contrast K] [--scale S]

It prints, per displacement, the median and mean of measured / true. With the defaults
(6-55 k event pixels a 320x240 slice), seed 1 gave medians of 1.81 at 0.5 px, 1.22 at 1 px,
1.03 at 1.5 px, then 0.99-1.00 from 2 to 8 px; seed 2 the same within 0.02. Short
displacements read long: what `altitude.min_feature_flow_px` weighs down.

Sparse slices read long displacements short. A smooth, low-contrast ground (`--contrast 0.1
--scale 3`: 800-3300 event pixels a slice, as a lawn seen from a few metres) gave, seed 1 then 2,
medians of 0.94 and 0.90 at 3 px, 0.77 and 0.78 at 5 px, 0.65 and 0.74 at 8 px, 0.70 and 0.83 at
12 px. With `--contrast 0.2` (2-21 k event pixels) 8 and 12 px read 0.98-0.99 again. On the
sparse ground, blurring both images, a 41 px window, 2x2 or 4x4 binning, the polarity encoding,
ON and OFF events tracked apart, corners on a grid, and LK started at the true displacement all
left 7-12 px displacements reading 0.6-0.8 (seed 1). With every pixel's first reference drawn
within a threshold of the first level (`--start-spread 1`) 5-12 px read 0.86-0.95 (seed 1) and
0.91-0.96 (seed 2): part of the bias is the events' memory of where the ground was.
"""
import argparse

import numpy as np

import evalt


def texture(rng, n, contrast, scale=1.0):
    """Log intensity: two octaves of smoothed noise (2 and 6 px, times `scale`), scaled to `contrast` standard
    deviations."""
    k = np.fft.fftfreq(n)
    k2 = k[:, None] ** 2 + k[None, :] ** 2
    spectrum = np.fft.fft2(rng.standard_normal((n, n)))
    fine = np.fft.ifft2(spectrum * np.exp(-2 * (np.pi * 2.0 * scale) ** 2 * k2)).real
    coarse = np.fft.ifft2(spectrum * np.exp(-2 * (np.pi * 6.0 * scale) ** 2 * k2)).real
    log_intensity = fine / fine.std() + 0.5 * coarse / coarse.std()
    return contrast * log_intensity / log_intensity.std(), k


def slices(log_spectrum, k, shape, velocity, window, count, threshold, steps_per_px, start_spread=0.0, rng=None):
    """Count images (w = 100, saturating) of `count` slices of `window` seconds. Each pixel's
    reference starts at the first image's level, or with `start_spread` > 0 that share of a
    threshold either side of it, drawn uniformly (as a sensor that ran before the slices)."""
    h, w = shape
    speed = np.hypot(*velocity)
    dt = 1.0 / (speed * steps_per_px)
    ky, kx = k[:, None], k[None, :]

    def at(t):
        phase = np.exp(-2j * np.pi * (kx * velocity[0] * t + ky * velocity[1] * t))
        return np.fft.ifft2(log_spectrum * phase).real[:h, :w]

    reference = at(0.0)
    if start_spread > 0:
        reference = reference + start_spread * threshold * (2 * rng.random(reference.shape) - 1)
    counts = np.zeros(shape, np.int32)
    images, t, end = [], 0.0, window
    while len(images) < count:
        t += dt
        change = at(t) - reference
        events = np.floor(np.abs(change) / threshold).astype(np.int32)
        reference += np.sign(change) * events * threshold
        counts += events
        if t >= end:
            images.append(np.minimum(255, 100 * counts).astype(np.uint8))
            counts[:] = 0
            end += window
    return images


def measure(images, velocity, window):
    """measured / true displacement along the motion, every tracked corner after the first pair."""
    detector = evalt.GradientScoredFast()
    tracker = evalt.PyrLK(window=(21, 21), levels=4)
    truth = np.asarray(velocity) * window
    ratios, corners = [], np.zeros((0, 2), np.float32)
    for i, image in enumerate(images):
        flow = tracker.process(image, int(i * window * 1e6), corners)
        if flow is not None and i >= 2:  # the first slice starts from a flat reference
            v = flow.vectors
            moved = (v["end"] - v["start"])[v["tracked"].astype(bool)]
            ratios.extend(moved @ truth / truth.dot(truth))
        corners, _ = detector.detect(image)
    return np.asarray(ratios)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--contrast", type=float, default=0.3, help="the log texture's standard deviation")
    parser.add_argument("--scale", type=float, default=1.0, help="the texture's feature size, times 2 and 6 px")
    parser.add_argument("--threshold", type=float, default=0.25, help="the event camera's log contrast threshold")
    parser.add_argument("--start-spread", type=float, default=0.0,
                        help="each pixel's first reference this share of a threshold about the first level, drawn")
    args = parser.parse_args()
    rng = np.random.default_rng(args.seed)
    log_intensity, k = texture(rng, 512, args.contrast, args.scale)
    spectrum = np.fft.fft2(log_intensity)
    window = 0.02
    print(f"seed {args.seed}, contrast {args.contrast}, scale {args.scale}, threshold {args.threshold}, 320x240, 20 ms slices")
    for displacement in (0.5, 1.0, 1.5, 2.0, 3.0, 5.0, 8.0, 12.0):
        speed = displacement / window
        velocity = (0.6 * speed, 0.8 * speed)
        images = slices(spectrum, k, (240, 320), velocity, window, 8, args.threshold, 8, args.start_spread,
                        np.random.default_rng(args.seed + 1000))
        r = measure(images, velocity, window)
        pixels = int(np.count_nonzero(images[-1]))
        if len(r) == 0:
            print(f"{displacement:4.1f} px a slice: no tracks, {pixels} event pixels")
            continue
        print(f"{displacement:4.1f} px a slice: measured / true median {np.median(r):.4f}, mean {r.mean():.4f}, "
              f"{len(r)} tracks, {pixels} event pixels")


if __name__ == "__main__":
    main()
