"""Shared by every tugdp node package: the scenario key spec, topic names and QoS, and the rclpy node runtime."""
