"""episode layer."""
