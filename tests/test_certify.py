"""certify.py: the Lemma 1 gain certificate from a run (residual, verdict, inputs, CLI)."""

from __future__ import annotations

import json
import math

import numpy as np
import pinocchio as pin
import pytest

from ptc_ndof import Scenario, certify
from ptc_ndof.cli import main
from ptc_ndof.design.certify import uncertainty_residual
from ptc_ndof.errors import ParameterError


def test_certificate_residual_matches_the_true_model():
    """l - l̂ read back from s' equals ABA_true(q, v, τ + d) - ABA_nominal(q, v, τ) - l̂."""
    scenario = Scenario(duration=4.0)
    built = scenario.build()
    result = scenario.run()
    t, residual = uncertainty_residual(result)
    plant, nominal = built.plant, built.nominal
    data0 = nominal.model.createData()
    truth = np.empty_like(residual)
    for k in range(t.size):
        q, v, tau = result.q[k], result.v[k], result.tau[k]
        a_true = pin.aba(plant.model, plant.data, q, v, tau + plant.disturbance(t[k], v))
        truth[k] = a_true - pin.aba(nominal.model, data0, q, v, tau) - result.l_hat[k]
    np.testing.assert_allclose(residual[100:], truth[100:], rtol=0, atol=0.05)
    assert np.max(np.abs(truth)) > 1.0  # a real signal, not two zeros agreeing
    cert = certify(result, t_start=1.0)
    np.testing.assert_allclose(cert.delta, np.abs(truth[t >= 1.0]).max(axis=0), atol=0.05)


def test_certificate_verdict_follows_lemma_1():
    result = Scenario(duration=6.0, controller_params={"k": [9.9, 30.0]}).run()
    cert = certify(result)
    factor = math.exp(3.0 / (2.0 * math.e))
    np.testing.assert_allclose(cert.threshold, cert.delta * factor)
    np.testing.assert_allclose(cert.margin, cert.k - cert.delta * factor)
    np.testing.assert_array_equal(cert.satisfied, cert.k > cert.delta * factor)
    assert cert.satisfied[1] and cert.k[1] == 30.0  # measured δ 11.8 rad/s²: 30 > 20.5
    assert cert.window == (pytest.approx(2.999), pytest.approx(5.998))  # second half
    text = str(cert)
    assert "Lemma 1 gain certificate" in text and "not a bound" in text
    assert text.count("\n") == 4  # title, header, two joints, verdict
    assert cert.to_dict()["holds"] == cert.holds


def test_certificate_needs_the_reaching_law_gains():
    ntsmc = Scenario(controller="ntsmc", duration=0.2).run()
    with pytest.raises(ParameterError, match="certify needs a run of ptc-rlc or baseline"):
        certify(ntsmc)
    bare = Scenario(duration=0.5).run()
    bare.meta = {}
    with pytest.raises(ParameterError, match="pass the gains explicitly"):
        certify(bare)
    cert = certify(bare, params={"k": 9.9, "lam": 3.0, "mu": 1.2, "eps": 0.05})
    assert cert.k.tolist() == [9.9, 9.9] and cert.joint_names == ["joint0", "joint1"]
    with pytest.raises(ParameterError, match="average must be an integer"):
        certify(bare, params={"k": 9.9, "lam": 3.0, "mu": 1.2, "eps": 0.05}, average=0)


def test_cli_run_certify_prints_the_certificate(capsys):
    assert main(["run", "--quiet", "--duration", "2", "--certify"]) == 0
    out = capsys.readouterr().out
    assert "Lemma 1 gain certificate (ptc-rlc" in out and "joint1" in out
    assert main(["run", "--quiet", "--duration", "2", "--certify", "--json"]) == 0
    cert = json.loads(capsys.readouterr().out)["certificate"]
    assert len(cert["delta"]) == 2 and isinstance(cert["holds"], bool)


def test_certify_lists_the_reaching_law_controllers_from_the_registry():
    from ptc_ndof.design.certify import certifiable

    assert set(certifiable()) >= {"ptc-rlc", "baseline"}
    assert "ntsmc" not in certifiable() and "ctpd" not in certifiable()
