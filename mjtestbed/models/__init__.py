"""Plants: the Plant interface, MJCF assets, MuJoCo plants, analytic twins, parameter sets."""
