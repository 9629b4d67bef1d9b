"""tests/rl: run torch single-threaded (tiny models on a shared 2-core machine). Restored
after each test."""

import pytest
import torch


@pytest.fixture(autouse=True)
def _single_thread_torch():
    n = torch.get_num_threads()
    torch.set_num_threads(1)
    yield
    torch.set_num_threads(n)
