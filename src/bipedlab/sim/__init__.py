"""The MuJoCo plant: scenes, sensors, disturbances, the control loop, logging."""
