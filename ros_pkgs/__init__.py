"""Thin rclpy nodes around the sim_core components (no physics here), recorder, player, launcher."""
