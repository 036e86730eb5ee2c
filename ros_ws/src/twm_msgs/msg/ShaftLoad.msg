# An external load on the motor shaft, stamped with the time it applies from (user -> the composed plant,
# twm_plant). It holds until the next one and adds to the load set by SetLoad. With the model node's
# shaft_load_sync in lockstep the plant waits at each tick t for one stamped >= t, as for the DriverCommand:
# a load computed from the state at t (a robot's gravity and inertia) then acts on [t, t + period).

std_msgs/Header header

# Torque on the shaft [N m], positive opposing positive speed.
float64 torque
# Inertia moved with the shaft [kg m^2], >= 0, added to the rotor's and the SetLoad inertia.
float64 inertia
