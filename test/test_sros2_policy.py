# Copyright 2026 The polode_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""
The shipped SROS2 policy is the one the contract generates, and allows what it should.

This machine has no SROS2 (no sros2 wheels, no security plugins): the generation is tested,
the enforcement is not.
"""

import os
import xml.etree.ElementTree as ET

from conftest import ROOT

from polode_ros.nodes import contract
from polode_ros.ros_tools import sros2_policy

SHIPPED = os.path.join(ROOT, 'msg_defs', 'sros2_policy.xml')


def _profiles(text):
    root = ET.fromstring(text)
    out = {}
    for enclave in root.iter('enclave'):
        prof = enclave.find('profiles/profile')
        topics = {kind: {t.text for block in prof.findall('topics') if block.get(kind) == 'ALLOW'
                         for t in block.findall('topic')} for kind in ('publish', 'subscribe')}
        out[enclave.get('path')] = (prof.get('ns'), prof.get('node'), topics)
    return out


def test_the_shipped_policy_is_the_generated_one():
    with open(SHIPPED, encoding='utf-8') as stream:
        assert stream.read() == sros2_policy.policy_xml(contract.load_contract())


def test_only_the_plant_publishes_the_state_and_only_the_controller_commands():
    prof = _profiles(sros2_policy.policy_xml(contract.load_contract()))
    pub = {path: topics['publish'] for path, (_, _, topics) in prof.items()}
    assert [p for p, t in pub.items() if '/polode/state' in t] == ['/polode_ros/plant_sim']
    assert [p for p, t in pub.items() if '/polode/damping_command' in t] == [
        '/polode_ros/controller']
    sub = prof['/polode_ros/mr_damper_driver'][2]['subscribe']
    assert '/polode/damping_command' in sub and '/polode/state' in sub
    assert [p for p, t in pub.items() if '/polode/coil_current' in t] == [
        '/polode_ros/mr_damper_driver']
    assert '/polode/coil_current' in prof['/polode_ros/plant_sim'][2]['subscribe']
    assert '/polode/state' in prof['/polode_ros/controller'][2]['subscribe']
    # every contract topic has exactly the publisher the contract names
    for key, entry in contract.load_contract()['topics'].items():
        name = entry['name'] if entry['name'].startswith('/') else '/' + entry['name']
        writers = {prof[p][1] for p, t in pub.items() if name in t}
        assert writers >= set(str(entry['publisher']).split(' ')[0].split(',')) - {''} or (
            key in ('clock', 'damper_rates')), key     # rates: a real suspension's sensors


def test_a_namespace_moves_the_relative_topics_only():
    prof = _profiles(sros2_policy.policy_xml(contract.load_contract(), '/car2'))
    ns, node, topics = prof['/polode_ros/plant_sim']
    assert ns == '/car2' and node == 'plant_sim'
    assert '/car2/polode/state' in topics['publish'] and '/diagnostics' in topics['publish']


def test_cli_writes_the_file_and_refuses_a_relative_namespace(tmp_path, capsys):
    out = tmp_path / 'policy.xml'
    assert sros2_policy.main(['--out', str(out)]) == 0
    assert out.read_text(encoding='utf-8') == sros2_policy.policy_xml(contract.load_contract())
    assert sros2_policy.main(['--namespace', 'car2']) == 2
    assert 'error' in capsys.readouterr().err


def test_the_lifecycle_nodes_may_serve_ros2_lifecycle():
    prof = sros2_policy.policy_xml(contract.load_contract())
    for enclave in ET.fromstring(prof).iter('enclave'):
        services = {s.text for s in enclave.iter('service')}
        node = enclave.find('profiles/profile').get('node')
        managed = node in ('controller', 'mr_damper_driver', 'state_estimator')
        assert ('~/change_state' in services) == managed, node
        assert ('~/get_state' in services) == managed, node
