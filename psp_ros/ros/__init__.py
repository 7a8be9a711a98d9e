"""Thin rclpy adapters: one node per module, message <-> domain codecs, QoS."""
