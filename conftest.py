"""
Settings for every test of the repository.

Tests never touch the user's cache: policies and Q-tables go to one temporary folder per
test session (``$XDG_CACHE_HOME/hrl_search``, removed at exit), so the member MDP is
solved at most once per run, however many tests need it.
"""

import atexit
import os
import shutil
import tempfile

_CACHE = tempfile.mkdtemp(prefix='hrl_search_test_cache_')
os.environ['XDG_CACHE_HOME'] = _CACHE
atexit.register(shutil.rmtree, _CACHE, ignore_errors=True)
