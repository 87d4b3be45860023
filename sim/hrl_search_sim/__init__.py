"""PyBullet burning-building world of hrl_search."""
