from setuptools import find_packages, setup

PACKAGE = 'hrl_search_tools'

setup(
    name=PACKAGE,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + PACKAGE]),
        ('share/' + PACKAGE, ['package.xml']),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='hrl_search maintainers',
    maintainer_email='maintainers@hrl-search.org',
    description=(
        'Command-line tools of hrl_search: a topic echo that finds the topic type from the'
        ' graph, the mission runner behind scripts/demo.sh and its map picture, the'
        " paper's tables (scripts/paper_tables.sh) and the benchmarks (scripts/bench.sh)."),
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'echo = hrl_search_tools.echo:main',
            'topic = hrl_search_tools.topic:main',
            'call = hrl_search_tools.call:main',
            'record = hrl_search_tools.record:main',
            'mission = hrl_search_tools.mission:main',
            'bench = hrl_search_tools.bench:main',
            'inject_fault = hrl_search_tools.fault:main',
            'paper_tables = hrl_search_tools.paper_tables:main',
            'qtable_save_bench = hrl_search_tools.qtable_save_bench:main',
        ],
    },
)
