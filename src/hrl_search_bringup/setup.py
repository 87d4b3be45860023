from glob import glob

from setuptools import setup

PACKAGE = 'hrl_search_bringup'

setup(
    name=PACKAGE,
    version='0.1.0',
    packages=[],
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + PACKAGE]),
        ('share/' + PACKAGE, ['package.xml']),
        ('share/' + PACKAGE + '/launch', glob('launch/*.launch.yaml')),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='hrl_search maintainers',
    maintainer_email='maintainers@hrl-search.org',
    description=(
        'Launch files of hrl_search for ros2 launch: the whole team, one member, the leader'
        ' alone.'),
    license='Apache-2.0',
)
