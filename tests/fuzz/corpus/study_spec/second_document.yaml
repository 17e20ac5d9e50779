flights: {seed: 1, duration: 0.3}
---
flights: {seed: 2}
