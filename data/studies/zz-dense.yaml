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
