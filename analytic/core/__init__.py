"""What every model of the vehicle shares: its parameters, roller layout and exact roller
profile, wheel mass split, torque inputs, axle friction, errors and work bounds."""
