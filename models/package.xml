<?xml version="1.0"?>
<package format="2">
  <name>bincell</name>
  <version>0.1.0</version>
  <description>Models of the visual-inertial bin-picking cell: RX60, F/T sensor,
    pneumatic gripper, bin, feeder, drop bin, markers, Kinect mount and parts.</description>
  <maintainer email="dev@example.org">bincell developers</maintainer>
  <license>BSD-3-Clause</license>
</package>
