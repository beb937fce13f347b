"""Independent Python reference of the hydraulic actuator model (docs/MODEL.md).

``model`` holds the model, ``scenarios`` the scenario definitions shared with the FMU tests,
``generate`` regenerates the committed traces in ``traces/``.
"""
