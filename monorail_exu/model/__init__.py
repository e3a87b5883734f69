"""The vehicle in Exudyn (the only subpackage that imports it): geometry, tyres, builder, solver, linearization."""
