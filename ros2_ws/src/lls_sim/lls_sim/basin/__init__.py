"""The basin of stability: random perturbations of the running robot and of the rigid-body model.

- :mod:`.perturbation`: lateral impulses, yaw impulses and speed steps, by size and phase of the stride;
- :mod:`.mujoco_trial`: one perturbation of the MuJoCo robot, recovered or not;
- :mod:`.rigid_trial`: the same perturbation through the rigid-body model's return map;
- :mod:`.monte_carlo`: the trials at scale (lls_sim.sweep), the CSV, the figure and the 95 % table.
"""
