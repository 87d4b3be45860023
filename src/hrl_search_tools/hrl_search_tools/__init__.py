"""hrl_search_tools package of hrl_search."""
