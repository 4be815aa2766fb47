"""step_sim.packing"""
