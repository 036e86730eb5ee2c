"""Reports on the physics, outside the runtime path: ``validation`` (``twm validate``), ``curves``
(``twm curves``), ``plots`` (``twm preset``), ``fit_geometry`` (the preset geometry's constraints) and
``opmap_check`` (the map against the full model)."""
