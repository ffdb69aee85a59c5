"""
Adaptive robust control with projection-based, rate-limited RLS; RC and PID baselines.

Seed eqs. (9)-(14); the design is in ``doc/controller.md``.
"""
