"""Ship-plus-disturbance plant, GNSS/gyro sensors, scenarios and the in-process closed loop of tugdp."""
