"""The 2D soccer world: geometry, physics (pymunk) and referee rules. No ROS here."""
