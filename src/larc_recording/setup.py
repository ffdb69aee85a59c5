from glob import glob

from setuptools import find_packages, setup

package_name = 'larc_recording'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        ('share/' + package_name + '/doc', glob('doc/*.md')),
    ],
    install_requires=['setuptools', 'PyYAML>=6.0', 'rosbags>=0.11', 'mcap>=1.6',
                      'zstandard>=0.22'],
    python_requires='>=3.10',
    zip_safe=True,
    maintainer='LARC AUV team',
    maintainer_email='auv-team@example.org',
    description='rosbag2 recording of the LARC stack: bag writer, CDR codecs, recorder node.',
    license='Apache-2.0',
    extras_require={'test': ['pytest']},
    entry_points={
        'console_scripts': [
            'larc_recorder = larc_recording.recorder_node:main',
            'larc_bag_recover = larc_recording.recover:main',
        ],
    },
)
