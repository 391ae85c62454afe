"""
The ROS 2 plumbing that the nodes and the simulator share (no node lives here).

``parameters`` declares and checks parameters, ``messages`` builds and reads messages,
``process`` runs a node's process (init, executor, signals, exit codes), ``lockstep`` is
the protocol between the simulator and its clients.
"""
