%YAML:1.0
---
mode: reset
window_size: 5
