"""Per-frame reductions: primary-sphere index, particle sums, τ (docs/model.md#analyses) on
hand-built sets."""

from __future__ import annotations

import math

import numpy as np
import pytest

from tribodem.analysis import (
    intra_particle_deviation,
    particle_labels,
    particle_sums,
    primary_index,
)
from tribodem.analysis.manifest import ParticleType
from tribodem.analysis.reductions import particle_totals
from tribodem.errors import DumpError


def test_primary_index_is_rank_of_id_within_mol(rng):
    # three bodies of 3, 2 and 4 spheres with consecutive ids, rows shuffled
    ids = np.arange(11, 20)
    mols = np.array([1, 1, 1, 2, 2, 3, 3, 3, 3])
    expect = np.array([0, 1, 2, 0, 1, 0, 1, 2, 3])
    perm = rng.permutation(ids.size)
    labels = particle_labels(ids[perm], mols[perm])
    np.testing.assert_array_equal(primary_index(ids[perm], labels), expect[perm])


def test_lone_spheres_are_their_own_particles():
    ids, mols = np.array([5, 6, 7]), np.array([0, 0, 2])
    labels = particle_labels(ids, mols)
    np.testing.assert_array_equal(labels, [-5, -6, 2])
    np.testing.assert_array_equal(primary_index(ids, labels), [0, 0, 0])
    np.testing.assert_array_equal(particle_labels(ids, None), [-5, -6, -7])


def test_particle_sums_and_totals():
    labels = np.array([2, 1, 2, 1, 3])
    uniq, sums = particle_sums(labels, np.array([1.0, 2.0, 3.0, 4.0, 5.0]))
    np.testing.assert_array_equal(uniq, [1, 2, 3])
    np.testing.assert_allclose(sums, [6.0, 4.0, 5.0])
    types = np.array([1, 2, 1, 2, 1])
    pt = {1: ParticleType(1, "a", 2e-7, 3e-8, 2, {}), 2: ParticleType(2, "b", 5e-7, 7e-8, 2, {})}
    n, area, mass = particle_totals(labels, types, pt)
    assert n == 3
    assert area == pytest.approx(
        2 * 2e-7 + 5e-7, rel=1e-6, abs=0
    )  # particles 2, 3 of type 1; particle 1 type 2
    assert mass == pytest.approx(2 * 3e-8 + 7e-8, rel=1e-6, abs=0)
    with pytest.raises(DumpError, match=r"atom type 2 is not in run\.json"):
        particle_totals(labels, types, {1: pt[1]})


def test_tau_hand_built():
    # two particles of three spheres: q by index i = 0, 1, 2
    q = np.array([[1.0, 2.0, 3.0], [3.0, 2.0, 1.0]]) * 1e-15
    idx = np.tile(np.arange(3), 2)
    tau, q_i = intra_particle_deviation(q.ravel(), idx)
    np.testing.assert_allclose(q_i, [2e-15, 2e-15, 2e-15])
    assert tau == 0.0  # index means all equal the overall mean
    q = np.array([[1.0, 2.0, 6.0], [1.0, 4.0, 6.0]]) * 1e-15
    tau, q_i = intra_particle_deviation(q.ravel(), idx)
    qs = 20.0 / 6
    expect = math.sqrt(((1 - qs) ** 2 + (3 - qs) ** 2 + (6 - qs) ** 2) / 3) / qs
    assert tau == pytest.approx(expect, rel=1e-12, abs=0)
    np.testing.assert_allclose(q_i, [1e-15, 3e-15, 6e-15])


def test_tau_sign_and_degenerate_cases():
    idx = np.array([0, 1, 0, 1])
    q = np.array([1.0, 3.0, 1.0, 3.0])
    tau_pos = intra_particle_deviation(q, idx)[0]
    assert intra_particle_deviation(-q, idx)[0] == pytest.approx(tau_pos, rel=1e-6, abs=0)
    assert intra_particle_deviation(q, idx)[0] == pytest.approx(1.0 / 2.0, rel=1e-6, abs=0)
    assert intra_particle_deviation(np.zeros(4), idx)[0] == 0.0
    assert math.isnan(intra_particle_deviation(np.array([1.0, -1.0]), np.array([0, 1]))[0])
    assert math.isnan(intra_particle_deviation(np.empty(0), np.empty(0, dtype=int))[0])
    # unequal counts per index: mean of index 2 from the one particle that has it
    tau, q_i = intra_particle_deviation(
        np.array([1.0, 1.0, 1.0, 1.0, 5.0]), np.array([0, 1, 0, 1, 2])
    )
    np.testing.assert_allclose(q_i, [1.0, 1.0, 5.0])
    qs = 9.0 / 5
    assert tau == pytest.approx(
        math.sqrt((2 * (1 - qs) ** 2 + (5 - qs) ** 2) / 3) / qs, rel=1e-6, abs=0
    )
