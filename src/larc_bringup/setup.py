from glob import glob

from setuptools import find_packages, setup

package_name = 'larc_bringup'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        ('share/' + package_name + '/doc', glob('doc/*.md')),
        ('share/' + package_name + '/launch', glob('launch/*.launch.py')),
        ('share/' + package_name + '/config', glob('config/*.yaml')),
    ],
    install_requires=['setuptools', 'numpy>=1.26', 'matplotlib>=3.6', 'rosbags>=0.11'],
    python_requires='>=3.10',
    zip_safe=True,
    maintainer='LARC AUV team',
    maintainer_email='auv-team@example.org',
    description='Launch and parameter files of the LARC stack.',
    license='Apache-2.0',
    extras_require={'test': ['pytest']},
    entry_points={
        'console_scripts': [
            'larc_trial = larc_bringup.cli:trial_main',
            'larc_campaign = larc_bringup.cli:campaign_main',
            'larc_compare = larc_bringup.cli:compare_main',
            'larc_montecarlo = larc_bringup.montecarlo_cli:main',
        ],
    },
)
