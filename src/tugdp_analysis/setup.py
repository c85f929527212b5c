from setuptools import find_packages, setup

PACKAGE = 'tugdp_analysis'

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
    maintainer='tugdp maintainers',
    maintainer_email='maintainers@tugdp.org',
    description='Tools on a tugdp run: summary, time series, figures, animation and replay from a bag, recovery '
                'of a bag that was never finished, the live topics, the live view for Foxglove and the DP '
                'capability analysis.',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'summary = tugdp_analysis.summary:main',
            'series = tugdp_analysis.bagseries:main',
            'plot = tugdp_analysis.plot:main',
            'animate = tugdp_analysis.animate:main',
            'replay = tugdp_analysis.replay:main',
            'recover = tugdp_analysis.recover:main',
            'topics = tugdp_analysis.topics:main',
            'capability = tugdp_analysis.capability:main',
            'live = tugdp_analysis.live:main',
        ],
    },
)
