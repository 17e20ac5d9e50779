# Seven dense flights (the `very-high` sensitivity: 2-7 events a pixel in a slice), with every
# event's time, with the default's one in k (about 4 kept a pixel), with 1 and 0.25 a pixel, and
# without the event times: what keeping a subset of the times costs where it is kept. About 3.5
# minutes with -j 2 on an idle 2-core machine.
name: dense
flights:
  - {group: start-at-3m, scenario: landing, start: 18, duration: 3, resolution: 320x240, sensitivity: very-high, seed: [13, 14, 30]}
  - {group: vga-distorted, scenario: mission, start: 11, duration: 3, resolution: 640x480, distortion_k1: -0.15, sensitivity: very-high, seed: [9, 10]}
  - {group: cruise, scenario: cruise, duration: 4, resolution: 320x240, sensitivity: very-high, seed: [1, 2]}
variants:
  every:
    tracker: {event_times_per_pixel: 0}
  per-px-4:
    tracker: {event_times_per_pixel: 4}
  per-px-1:
    tracker: {event_times_per_pixel: 1}
  per-px-0.25:
    tracker: {event_times_per_pixel: 0.25}
  no-times:
    tracker: {local_event_times: 0}
