"""A study on a Dask cluster reached over TLS with certificates (docs/cluster.md): self-signed CA, local cluster.

The scheduler and workers require encryption and a certificate signed by the CA; the client (``Engine``,
what ``rrs --scheduler tls://...`` uses) takes its certificate from the Dask configuration, as the
documentation's environment variables set it. Without a certificate the client is refused.
"""

import datetime
import ipaddress

import dask
import pytest
from cryptography import x509
from cryptography.hazmat.primitives import hashes, serialization
from cryptography.hazmat.primitives.asymmetric import ec
from cryptography.x509.oid import NameOID
from distributed import LocalCluster
from distributed.security import Security

from rhc.studies.engine import Engine
from rhc.studies.experiment import ExperimentConfig
from rhc.studies.operability import run_operability

SHORT = ExperimentConfig(duration=20.0, identification_time=60.0)


def _write_credentials(folder):
    """A CA and one certificate it signed for localhost / 127.0.0.1 (PEM files)."""
    now = datetime.datetime.now(datetime.UTC)
    ca_key = ec.generate_private_key(ec.SECP256R1())
    ca_name = x509.Name([x509.NameAttribute(NameOID.COMMON_NAME, "rrs test CA")])
    ca = (x509.CertificateBuilder().subject_name(ca_name).issuer_name(ca_name).public_key(ca_key.public_key())
          .serial_number(x509.random_serial_number()).not_valid_before(now - datetime.timedelta(minutes=5))
          .not_valid_after(now + datetime.timedelta(days=1))
          .add_extension(x509.BasicConstraints(ca=True, path_length=None), critical=True)
          .sign(ca_key, hashes.SHA256()))
    key = ec.generate_private_key(ec.SECP256R1())
    cert = (x509.CertificateBuilder()
            .subject_name(x509.Name([x509.NameAttribute(NameOID.COMMON_NAME, "localhost")]))
            .issuer_name(ca_name).public_key(key.public_key()).serial_number(x509.random_serial_number())
            .not_valid_before(now - datetime.timedelta(minutes=5)).not_valid_after(now + datetime.timedelta(days=1))
            .add_extension(x509.SubjectAlternativeName([x509.DNSName("localhost"),
                                                        x509.IPAddress(ipaddress.ip_address("127.0.0.1"))]),
                           critical=False)
            .sign(ca_key, hashes.SHA256()))
    paths = {"ca": folder / "ca.pem", "cert": folder / "cert.pem", "key": folder / "key.pem"}
    paths["ca"].write_bytes(ca.public_bytes(serialization.Encoding.PEM))
    paths["cert"].write_bytes(cert.public_bytes(serialization.Encoding.PEM))
    paths["key"].write_bytes(key.private_bytes(serialization.Encoding.PEM, serialization.PrivateFormat.PKCS8,
                                               serialization.NoEncryption()))
    return {k: str(v) for k, v in paths.items()}


def test_a_study_over_tls_gives_the_serial_numbers_and_refuses_a_client_without_certificate(tmp_path):
    cred = _write_credentials(tmp_path)
    security = Security(tls_ca_file=cred["ca"], tls_scheduler_cert=cred["cert"], tls_scheduler_key=cred["key"],
                        tls_worker_cert=cred["cert"], tls_worker_key=cred["key"], tls_client_cert=cred["cert"],
                        tls_client_key=cred["key"], require_encryption=True)
    kw = dict(speeds_kn=[15], headings_deg=[90], hs=[2.5], period=7.5, controllers=("open", "rhc"),
              realisations=1, seed=5, base=SHORT)
    serial = run_operability(**kw)
    client_config = {"distributed.comm.tls.ca-file": cred["ca"], "distributed.comm.tls.client.cert": cred["cert"],
                     "distributed.comm.tls.client.key": cred["key"], "distributed.comm.require-encryption": True}
    with LocalCluster(n_workers=1, threads_per_worker=1, processes=False, protocol="tls://", host="127.0.0.1",
                      security=security, dashboard_address=None) as cluster:
        address = cluster.scheduler_address
        assert address.startswith("tls://")
        with dask.config.set(client_config), Engine(address) as engine:
            assert engine.n_workers == 1
            over_tls = run_operability(engine=engine, **kw)
        with dask.config.set({"distributed.comm.tls.ca-file": cred["ca"]}), pytest.raises(Exception):  # noqa: B017
            with Engine(address):
                pass
    assert over_tls["cells"] == serial["cells"] and over_tls["failures"] == []
