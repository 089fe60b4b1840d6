"""Wrist sensors (SPEC section 4): F/T from the weld's reaction wrench, IMU (Drake's
Gyroscope and Accelerometer plus noise and bias), encoders (quantisation, Kalman filter)
and the sensor frame's kinematics from the filtered joint signals."""
