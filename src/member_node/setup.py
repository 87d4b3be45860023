from glob import glob

from setuptools import find_packages, setup

PACKAGE = 'member_node'

setup(
    name=PACKAGE,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + PACKAGE]),
        ('share/' + PACKAGE, ['package.xml']),
        ('share/' + PACKAGE + '/config', glob('config/*.yaml')),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='hrl_search maintainers',
    maintainer_email='maintainers@hrl-search.org',
    description=(
        'Member robot node of hrl_search: classifies camera frames with OpenCV, keeps its'
        ' own Q-table, moves, and reports heartbeats and block status to the leader.'),
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'member = member_node.member:main',
            'classify = member_node.classify_cli:main',
        ],
    },
)
