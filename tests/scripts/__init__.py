"""Programs the tests run in fresh processes (OMPL takes one seed per process)."""
