"""DDS domain claims: never two holders of one id on a machine, whoever they are."""

import os
from pathlib import Path
import subprocess
import sys
import time

from hrl_search_tools.domains import claim_domain, domains_in_use
import pytest

HOLD = """
import sys, time
from pathlib import Path
from hrl_search_tools.domains import claim_domain
claim = claim_domain([int(sys.argv[1])], lock_dir=Path(sys.argv[2]), skip_in_use=False)
print(claim.domain, flush=True)
time.sleep(60)
"""


def test_two_claims_in_one_process_get_different_ids(tmp_path: Path) -> None:
    with claim_domain(range(201, 205), lock_dir=tmp_path, skip_in_use=False) as first:
        with claim_domain(range(201, 205), lock_dir=tmp_path, skip_in_use=False) as second:
            assert (first, second) == (201, 202)
    # both released: the first id is free again
    with claim_domain(range(201, 205), lock_dir=tmp_path, skip_in_use=False) as again:
        assert again == 201


def test_an_id_held_by_another_process_is_skipped_until_it_ends(tmp_path: Path) -> None:
    holder = subprocess.Popen([sys.executable, '-c', HOLD, '201', str(tmp_path)],
                              stdout=subprocess.PIPE, text=True)
    try:
        assert holder.stdout is not None and holder.stdout.readline().strip() == '201'
        with claim_domain(range(201, 205), lock_dir=tmp_path, skip_in_use=False) as domain:
            assert domain == 202
        with pytest.raises(RuntimeError, match='no free DDS domain among 1 ids'):
            claim_domain([201], lock_dir=tmp_path, skip_in_use=False)
    finally:
        holder.kill()
        holder.wait()
    # the kernel dropped the dead holder's lock: no stale claim
    with claim_domain([201], lock_dir=tmp_path, skip_in_use=False) as domain:
        assert domain == 201


def test_an_id_a_running_process_uses_is_skipped(tmp_path: Path) -> None:
    # a node started by hand takes no lock; its environment shows its domain
    node = subprocess.Popen(['sleep', '60'], env=dict(os.environ, ROS_DOMAIN_ID='203'))
    try:
        deadline = time.monotonic() + 5.0
        while 203 not in domains_in_use() and time.monotonic() < deadline:
            time.sleep(0.05)
        assert 203 in domains_in_use()
        with claim_domain([203, 204], lock_dir=tmp_path) as domain:
            assert domain == 204
    finally:
        node.kill()
        node.wait()
    with claim_domain([203, 204], lock_dir=tmp_path) as domain:
        assert domain == 203


def test_release_is_idempotent_and_the_default_folder_is_shared(tmp_path: Path) -> None:
    claim = claim_domain(range(1, 101))
    try:
        assert claim.path.parent.name == 'hrl_search-domains' and claim.path.exists()
        assert 1 <= claim.domain <= 100
        with claim_domain(range(1, 101)) as other:
            assert other != claim.domain
    finally:
        claim.release()
        claim.release()
