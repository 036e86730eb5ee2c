"""twm_model.physics: the ROS-free numpy/scipy motor model (thesis: T. S. Glenn, MIT 2002).

Linear half (issue 3): ``materials``, ``shape_functions``, ``cross_section``, ``rayleigh_ritz``,
``presets``, ``motor`` (``build_motor``), ``plots``, ``fit_geometry``. Modules are imported on demand.
"""
