"""member_node package of hrl_search."""
