"""The paper's GA operators: elite kept unchanged, 3-point crossover, 3% mutation, randoms."""

import numpy as np

from cnnum.evolve import ga
from cnnum.evolve.ask_tell import Individual

CFG = ga.GAConfig()


def test_next_generation_composition():
    rng = np.random.default_rng(0)
    pop = ga.random_genomes(rng, 30, 19, CFG)
    fit = rng.normal(size=30)
    new, known = ga.next_generation(rng, pop, fit, CFG)
    order = np.argsort(-fit)[:10]
    np.testing.assert_array_equal(new[:10], pop[order])         # elite unchanged...
    np.testing.assert_array_equal(known[:10], fit[order])       # ...and not re-evaluated
    assert np.all(np.isnan(known[10:]))
    assert new.shape == (30, 19) and np.all((new >= -1) & (new <= 1))
    elite_rows = {tuple(r) for r in pop[order]}
    assert not any(tuple(r) in elite_rows for r in new[20:])    # 10 fresh randoms


def test_crossover_has_three_cut_points():
    rng = np.random.default_rng(1)
    a, b = np.zeros(19), np.ones(19)
    for _ in range(50):
        child = ga.crossover(rng, a, b, 3)
        switches = np.count_nonzero(np.diff(child))
        assert switches == 3 and child[0] == 0


def test_mutation_rate_is_three_percent():
    rng = np.random.default_rng(2)
    g = np.full(19, 5.0)                     # outside the gene range: mutated genes show
    changed = sum(np.count_nonzero(ga.mutate(rng, g, CFG) != 5.0) for _ in range(4000))
    assert abs(changed / (4000 * 19) - 0.03) < 0.004


def test_same_seed_same_generation():
    def one(seed):
        rng = np.random.default_rng(seed)
        pop = ga.random_genomes(rng, 30, 19, CFG)
        return ga.next_generation(rng, pop, np.arange(30.0), CFG)[0]
    np.testing.assert_array_equal(one(4), one(4))


def _told_ga(seed, cfg=CFG):
    """A GA told a random first generation with random fitnesses."""
    opt = ga.GA(cfg, 19, np.random.default_rng(seed))
    pop, known = opt.ask()
    assert np.all(np.isnan(known))
    fit = np.random.default_rng(seed + 100).normal(size=len(pop))
    opt.tell(pop, fit)
    return opt, pop, fit


def test_each_child_is_a_crossover_of_two_elite_parents_plus_mutation():
    opt, pop, fit = _told_ga(5)
    new, known = opt.ask()
    elite = pop[np.argsort(-fit)[:CFG.elite]]
    np.testing.assert_array_equal(new[:CFG.elite], elite)
    mutated = 0
    for child in new[CFG.elite:CFG.elite + CFG.children]:
        match = child[None, :] == elite                  # which elite parent has each gene
        fresh = ~match.any(axis=0)                       # in no elite parent: mutated
        parents = [(i, j) for i in range(CFG.elite) for j in range(i + 1, CFG.elite)
                   if np.all((match[i] | match[j])[~fresh])]
        assert len(parents) == 1, "genes from exactly one pair of elite parents"
        i, j = parents[0]
        assert match[i].any() and match[j].any()         # both parents contribute
        source = np.where(match[i], 0, 1)[~fresh]
        assert np.count_nonzero(np.diff(source)) <= CFG.crossover_points
        assert np.all((child[fresh] >= CFG.gene_low) & (child[fresh] <= CFG.gene_high))
        mutated += int(fresh.sum())
    assert 0 < mutated < 0.15 * CFG.children * 19      # about 3% of the genes


def test_ga_state_round_trips_through_json():
    import json

    opt, _, _ = _told_ga(6)
    again = ga.GA.from_state(json.loads(json.dumps(opt.state())))
    a, b = opt.ask(), again.ask()
    np.testing.assert_array_equal(a.genomes, b.genomes)
    np.testing.assert_array_equal(a.fitness, b.fitness)


def test_a_carried_start_keeps_its_fitness():
    start = Individual(np.full(19, 0.5), 1.25)
    carried = ga.GA(CFG, 19, np.random.default_rng(7), start).ask()
    np.testing.assert_array_equal(carried.genomes[0], start.genes)
    assert carried.fitness[0] == 1.25 and np.all(np.isnan(carried.fitness[1:]))
    rng = np.random.default_rng(7)         # a whole generation is drawn, then replaced
    ga.random_genomes(rng, 30, 19, CFG)
    np.testing.assert_array_equal(carried.genomes[1:], ga.random_genomes(rng, 29, 19, CFG))
