"""step_sim.sim"""
