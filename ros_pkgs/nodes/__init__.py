"""The bench's rclpy nodes: thin wrappers that move sim_core records in and out of messages."""
