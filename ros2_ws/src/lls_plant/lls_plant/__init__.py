"""The MuJoCo robot's 1 ms period in C (``src/plant.c``) and the standalone closed loop
(``src/closed_loop.c``) that runs it with the board firmware's servo, no Python per period.

:mod:`lls_plant.plant_library` loads ``liblls_plant.so``; lls_sim's RobotSim and
MujocoBackend (lls_sim.mujoco_model) drive it.
"""
