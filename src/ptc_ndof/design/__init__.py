"""Gain design from the built world: the lumped-uncertainty bound and the gain designer
(:mod:`~ptc_ndof.design.gains`), the sampled-loop guards (:mod:`~ptc_ndof.design.guards`),
Lemma 1's gain certificate (:mod:`~ptc_ndof.design.certify`) and the feasibility check
(:mod:`~ptc_ndof.design.feasibility`).

It takes the world it designs for (robot, nominal model, true plant, reference:
:class:`~ptc_ndof.simulation.world.World`), never a Scenario: the Scenario sits above it. It
may import :mod:`ptc_ndof.simulation`, the controllers, the plant, the laws, the model and the
shared tooling.
"""
