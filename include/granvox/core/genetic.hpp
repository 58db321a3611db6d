/// @file genetic.hpp  A seeded genetic algorithm over genomes of fixed length with genes drawn
/// from {0, ..., alphabet - 1}: what the design search (packing/design.hpp) runs on voxel
/// assignments, once on a cheap surrogate and once on full simulations.
///
/// Generational, with elitism: each generation keeps its `elite` fittest genomes and fills the
/// rest with children of two parents, each parent the fittest of `tournament` genomes drawn at
/// random; a child takes each gene from either parent with even odds (uniform crossover, with
/// probability `crossover`; otherwise it copies the first parent) and then replaces each gene by
/// a random one with probability `mutation` (default 1/genes: one gene per child on average).
/// Every distinct genome is evaluated once (a cache), so a stalled population costs nothing and
/// an expensive fitness can be budgeted by `max_evaluations`. The random stream is mt19937_64
/// through Boost's distributions: the same seed gives the same search on every platform.
///
/// Written here rather than taken from a library: none of the packages this project may depend
/// on (docs/DESIGN.md, "Written by hand") has one, and what the search needs is the sixty lines
/// below.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <numeric>
#include <random>
#include <stdexcept>
#include <utility>
#include <vector>

#include <boost/random/uniform_int_distribution.hpp>
#include <boost/random/uniform_real_distribution.hpp>

namespace granvox {

/// Settings of evolve().
struct genetic_params {
    int population = 32;      ///< genomes per generation (>= 2)
    int generations = 40;     ///< generations bred after the first one (>= 0)
    int elite = 2;            ///< fittest genomes carried unchanged into the next generation
    int tournament = 3;       ///< genomes drawn for each parent (the fittest of them wins)
    double crossover = 0.9;   ///< probability that a child mixes its parents gene by gene
    double mutation = -1;     ///< probability per gene of a random replacement (< 0: 1 / genes)
    long max_evaluations = 0; ///< stop after a generation that reaches this many (0: no limit)
    std::uint64_t seed = 0;
};

/// One genome and its fitness (larger is better; a NaN fitness counts as -infinity).
struct scored_genome {
    std::vector<int> genes;
    double fitness;
};

/// What evolve() found: every distinct genome it evaluated, fittest first (ties in lexicographic
/// order of the genomes), and the generations it ran.
struct genetic_result {
    std::vector<scored_genome> evaluated;
    int generations = 0;

    const scored_genome& best() const { return evaluated.front(); }
};

/// Maximises fitness(genes) over genomes of `genes` genes in [0, alphabet). The first generation
/// is `seeds` (the first `population` of them, each checked) completed by random genomes.
/// progress(generation, generations, best fitness, evaluations) is called once per generation.
/// Throws std::invalid_argument on bad settings or a seed of the wrong shape.
template <class Fitness, class Progress>
genetic_result evolve(int genes, int alphabet, const genetic_params& prm,
                      const std::vector<std::vector<int>>& seeds, Fitness&& fitness,
                      Progress&& progress) {
    if (genes < 1 || alphabet < 1)
        throw std::invalid_argument("evolve: a genome needs at least one gene and one allele");
    if (prm.population < 2 || prm.generations < 0 || prm.elite < 0 || prm.elite >= prm.population ||
        prm.tournament < 1 || !(prm.crossover >= 0) || !(prm.crossover <= 1) ||
        !(prm.mutation <= 1))
        throw std::invalid_argument("evolve: population >= 2, 0 <= elite < population, "
                                    "tournament >= 1, crossover and mutation probabilities");
    const double mutation = prm.mutation < 0 ? 1.0 / double(genes) : prm.mutation;
    std::mt19937_64 rng(prm.seed);
    boost::random::uniform_int_distribution<int> allele(0, alphabet - 1);
    boost::random::uniform_int_distribution<int> member(0, prm.population - 1);
    boost::random::uniform_real_distribution<double> unit(0.0, 1.0);

    std::map<std::vector<int>, double> cache;
    auto score = [&](const std::vector<int>& g) {
        const auto it = cache.find(g);
        if (it != cache.end())
            return it->second;
        const double f = double(fitness(g));
        const double v = std::isnan(f) ? -std::numeric_limits<double>::infinity() : f;
        cache.emplace(g, v);
        return v;
    };

    std::vector<std::vector<int>> pop;
    for (const auto& s : seeds) {
        if (int(pop.size()) == prm.population)
            break;
        if (int(s.size()) != genes ||
            std::any_of(s.begin(), s.end(), [&](int a) { return a < 0 || a >= alphabet; }))
            throw std::invalid_argument("evolve: a seed genome has the wrong length or a gene "
                                        "outside the alphabet");
        pop.push_back(s);
    }
    while (int(pop.size()) < prm.population) {
        std::vector<int> g(std::size_t(genes), 0);
        for (int& a : g)
            a = allele(rng);
        pop.push_back(std::move(g));
    }

    genetic_result out;
    std::vector<double> fit(pop.size());
    std::vector<std::size_t> rank(pop.size());
    for (int gen = 0;; ++gen) {
        for (std::size_t i = 0; i < pop.size(); ++i)
            fit[i] = score(pop[i]);
        std::iota(rank.begin(), rank.end(), std::size_t(0));
        std::stable_sort(rank.begin(), rank.end(),
                         [&](std::size_t a, std::size_t b) { return fit[a] > fit[b]; });
        out.generations = gen;
        progress(gen, prm.generations, fit[rank[0]], long(cache.size()));
        if (gen == prm.generations ||
            (prm.max_evaluations > 0 && long(cache.size()) >= prm.max_evaluations))
            break;
        // The fittest of `tournament` members drawn at random: the best rank drawn.
        auto parent = [&]() -> const std::vector<int>& {
            int best = member(rng);
            for (int t = 1; t < prm.tournament; ++t)
                best = std::min(best, member(rng));
            return pop[rank[std::size_t(best)]];
        };
        std::vector<std::vector<int>> next;
        for (int e = 0; e < prm.elite; ++e)
            next.push_back(pop[rank[std::size_t(e)]]);
        while (int(next.size()) < prm.population) {
            const std::vector<int>& a = parent();
            const std::vector<int>& b = parent();
            std::vector<int> child = a;
            if (unit(rng) < prm.crossover)
                for (std::size_t k = 0; k < child.size(); ++k)
                    if (unit(rng) < 0.5)
                        child[k] = b[k];
            for (int& g : child)
                if (unit(rng) < mutation)
                    g = allele(rng);
            next.push_back(std::move(child));
        }
        pop = std::move(next);
    }
    for (auto& [g, f] : cache)
        out.evaluated.push_back({g, f});
    std::stable_sort(
        out.evaluated.begin(), out.evaluated.end(),
        [](const scored_genome& a, const scored_genome& b) { return a.fitness > b.fitness; });
    return out;
}

} // namespace granvox
