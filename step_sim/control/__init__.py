"""step_sim.control"""
