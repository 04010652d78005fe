# sim_stand: owned by the simulator issue.
