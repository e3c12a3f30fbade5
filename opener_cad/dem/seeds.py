"""The seeds of the soil beds: LIGGGHTS takes a prime above 10000 for its random numbers."""

from __future__ import annotations

from ..errors import ParameterError

#: The seed of ``dem run`` and of a study's first bed.
DEFAULT_SEED = 10007
_LIMIT = 2 ** 31


def is_prime(n: int) -> bool:
    return n > 1 and all(n % k for k in range(2, int(n ** 0.5) + 1))


def next_prime(n: int) -> int:
    """The smallest prime at least ``n``."""
    while not is_prime(n):
        n += 1
    return n


def check_seed(seed: int, name: str = "seed") -> int:
    """``seed`` if it is a prime above 10000 (LIGGGHTS' rule for its random seeds), else a ParameterError."""
    if isinstance(seed, bool) or not isinstance(seed, int) or not (10000 < seed < _LIMIT and is_prime(seed)):
        suggestion = next_prime(max(int(seed), 10001)) if isinstance(seed, int) and seed < _LIMIT else DEFAULT_SEED
        raise ParameterError(name, seed, f"must be a prime number above 10000 (LIGGGHTS' rule), e.g. {suggestion}")
    return seed


def primes_from(base: int, count: int) -> list[int]:
    """``base`` and the ``count - 1`` primes after it."""
    seeds = [check_seed(base)]
    while len(seeds) < count:
        seeds.append(next_prime(seeds[-1] + 1))
    return seeds
