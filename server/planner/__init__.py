"""The catch-and-throw trajectory optimizer: constraint objects (paper eqs. 2-12), presets, solver."""
