from setuptools import find_packages, setup

PACKAGE = 'tugdp_dev'

setup(
    name=PACKAGE,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    # the document templates and the viewer's page and npm manifest, read beside the modules
    package_data={PACKAGE: ['templates/*.j2', 'viewer/*']},
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + PACKAGE]),
        ('share/' + PACKAGE, ['package.xml']),
    ],
    install_requires=['setuptools'],
    zip_safe=False,  # the templates and viewer files are read as files
    maintainer='tugdp maintainers',
    maintainer_email='maintainers@tugdp.org',
    description='The development tools of a tugdp checkout: the run launcher and its layouts, the bench, chaos, '
                'Monte Carlo and tuning studies, the golden bag and the generated documents.',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'run = tugdp_dev.run:main',
            'golden = tugdp_dev.golden:main',
            'chaos = tugdp_dev.chaos:main',
            'montecarlo = tugdp_dev.montecarlo:main',
            'observers = tugdp_dev.observers:main',
            'docs = tugdp_dev.reproduction:main',
            'reliability = tugdp_dev.reliability:main',
            'bench = tugdp_dev.bench:main',
            'bench-doc = tugdp_dev.bench_doc:main',
            'capability-doc = tugdp_dev.capability_doc:main',
            'tune = tugdp_dev.tune:main',
            'interfaces = tugdp_dev.interfaces:main',
            'steptrace = tugdp_dev.steptrace:main',
            'viewer = tugdp_dev.viewer:main',
        ],
    },
)
