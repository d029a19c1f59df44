"""The live dashboard's ROS-free parts: view model (`views`, `history`), bag replay
(`replay`), rig controls and access policy (`controls`), and the Bokeh page (`page`,
`server`). The rclpy adapter is `rotor_diagnostics.ros.dashboard`."""
