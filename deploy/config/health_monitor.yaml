# health_monitor: watches evfuse/health from every service.
service:
  name: health_monitor          # instance name on evfuse/health
  log_level: info               # trace | debug | info | warn | error | critical | off
  health_rate_hz: 1.0           # Hz (0.01..100), rate of this service's evfuse/health samples
dds:
  domain_id: 0                  # DDS domain (0..232)
  profiles_file: ../dds/evfuse_profiles.xml   # relative to this file
  participant_profile: evfuse_local           # see deploy/dds/evfuse_profiles.xml
monitor:
  report_period_s: 5.0          # s, how often the status table is logged
  stale_after_s: 3.0            # s, a service silent this long is reported STALE
  json_lines_path: ""           # "" = off; else append one JSON object per received sample
