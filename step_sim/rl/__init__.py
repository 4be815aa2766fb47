"""step_sim.rl"""
