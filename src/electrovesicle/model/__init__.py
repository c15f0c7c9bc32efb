"""The model: typed parameters, presets, config files and overrides, nondimensional scaling, initial shapes."""
