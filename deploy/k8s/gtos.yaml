# GTOS on Kubernetes: workers as a Deployment (one process and 1 CPU per pod), the coordinator
# as a Job with the run directory on a PersistentVolumeClaim (workers and trainer need no shared
# filesystem: assets travel over DDS) and the trainer as a Deployment, all from one image.
#
# The image: gtos:0.1.0, deploy/container/Containerfile (Debian bookworm + the gtos package; its
# default command is gtos-worker). Build it from the package and push it where the cluster pulls:
#   bash deploy/package.sh                                # build-pkg/gtos_0.1.0_amd64.deb
#   bash deploy/container/build.sh                        # podman build -> gtos:0.1.0
#   podman tag gtos:0.1.0 REGISTRY/gtos:0.1.0 && podman push REGISTRY/gtos:0.1.0
# and set `image:` below to REGISTRY/gtos:0.1.0 (or load gtos:0.1.0 into the nodes' image store).
#   kubectl apply -f deploy/k8s/gtos.yaml
#   kubectl scale deployment/gtos-worker --replicas=32
# Every path below is one the package installs (/usr/bin, /usr/share/gtos) or a volume; the
# image sets CYCLONEDDS_URI=file:///usr/share/gtos/dds/cluster.xml, GTOS_DDS_INTERFACE=eth0 and
# GTOS_CACHE_DIR=/var/cache/gtos, and runs as the package's gtos user (uid 10001). The run's
# config: a preset of /usr/share/gtos/presets/, or your own in a ConfigMap mounted over a file.
# tests/deploy (ctest -L deploy) runs these containers with these settings under podman.
#
# Discovery: no multicast in most clusters, so Cyclone uses unicast peers (GTOS_DDS_PEERS).
# Cyclone 0.10 resolves a peer name once, at start, and keeps only its first address; a
# headless Service listing many pods is therefore no use as a peer list, and one pointing at a
# single pod goes stale when that pod is replaced. The coordinator and the trainer get plain
# (ClusterIP) Services on Cyclone's UDP ports instead: the name resolves before the pod exists,
# and the address stays the same across pod restarts. Every process lists both; workers are
# found by the coordinator from their own announcements (one side of a pair suffices).
# Ports: DDS domain 0, one process per pod (participant index 0): 7410 discovery, 7411 data.
---
apiVersion: v1
kind: Service
metadata:
  name: gtos-coordinator
  labels: {app.kubernetes.io/part-of: gtos}
spec:
  selector: {app: gtos-coordinator}
  ports:
    - {name: dds-discovery, protocol: UDP, port: 7410, targetPort: 7410}
    - {name: dds-data, protocol: UDP, port: 7411, targetPort: 7411}
---
apiVersion: v1
kind: Service
metadata:
  name: gtos-trainer
  labels: {app.kubernetes.io/part-of: gtos}
spec:
  selector: {app: gtos-trainer}
  ports:
    - {name: dds-discovery, protocol: UDP, port: 7410, targetPort: 7410}
    - {name: dds-data, protocol: UDP, port: 7411, targetPort: 7411}
---
apiVersion: v1
kind: PersistentVolumeClaim
metadata:
  name: gtos-runs
  labels: {app.kubernetes.io/part-of: gtos}
spec:
  accessModes: [ReadWriteOnce]
  resources:
    requests: {storage: 20Gi}
---
apiVersion: apps/v1
kind: Deployment
metadata:
  name: gtos-worker
  labels: {app: gtos-worker, app.kubernetes.io/part-of: gtos}
spec:
  replicas: 4
  selector:
    matchLabels: {app: gtos-worker}
  template:
    metadata:
      labels: {app: gtos-worker, app.kubernetes.io/part-of: gtos}
    spec:
      terminationGracePeriodSeconds: 20
      containers:
        - name: worker
          image: gtos:0.1.0
          imagePullPolicy: IfNotPresent
          command: [/usr/bin/gtos-worker, --threads, "1"]
          env:
            - {name: GTOS_DDS_PEERS, value: "gtos-coordinator,gtos-trainer"}
          resources:
            requests: {cpu: "1", memory: 1Gi}
            limits: {cpu: "1", memory: 2Gi}
          volumeMounts:
            - {name: cache, mountPath: /var/cache/gtos}
          securityContext:
            runAsNonRoot: true
            runAsUser: 10001
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities: {drop: [ALL]}
      securityContext: {fsGroup: 10001}
      volumes:
        - name: cache
          emptyDir: {}
---
apiVersion: apps/v1
kind: Deployment
metadata:
  name: gtos-trainer
  labels: {app: gtos-trainer, app.kubernetes.io/part-of: gtos}
spec:
  replicas: 1
  selector:
    matchLabels: {app: gtos-trainer}
  template:
    metadata:
      labels: {app: gtos-trainer, app.kubernetes.io/part-of: gtos}
    spec:
      containers:
        - name: trainer
          image: gtos:0.1.0
          imagePullPolicy: IfNotPresent
          command: [/usr/bin/gtos-trainer, --watch]
          env:
            - {name: GTOS_DDS_PEERS, value: "gtos-coordinator,gtos-trainer"}
          resources:
            requests: {cpu: "2", memory: 2Gi}
            limits: {cpu: "2", memory: 4Gi}
          volumeMounts:
            - {name: cache, mountPath: /var/cache/gtos}
          securityContext:
            runAsNonRoot: true
            runAsUser: 10001
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities: {drop: [ALL]}
      securityContext: {fsGroup: 10001}
      volumes:
        - name: cache
          emptyDir: {}
---
apiVersion: batch/v1
kind: Job
metadata:
  name: gtos-coordinator
  labels: {app: gtos-coordinator, app.kubernetes.io/part-of: gtos}
spec:
  # A crashed coordinator restarts in the same pod (same address) and resumes from its job
  # store on the volume; a replaced pod resumes as well.
  backoffLimit: 6
  template:
    metadata:
      labels: {app: gtos-coordinator, app.kubernetes.io/part-of: gtos}
    spec:
      restartPolicy: OnFailure
      securityContext: {fsGroup: 10001}
      containers:
        - name: coordinator
          image: gtos:0.1.0
          imagePullPolicy: IfNotPresent
          command: [/usr/bin/gtos-coordinator, run, --config, /usr/share/gtos/presets/quick.yaml,
                    --run-dir, /var/lib/gtos/runs/main, --executor, dds]
          env:
            - {name: GTOS_DDS_PEERS, value: "gtos-coordinator,gtos-trainer"}
          resources:
            requests: {cpu: "1", memory: 2Gi}
            limits: {cpu: "2", memory: 4Gi}
          volumeMounts:
            - {name: runs, mountPath: /var/lib/gtos/runs}
            - {name: cache, mountPath: /var/cache/gtos}
          securityContext:
            runAsNonRoot: true
            runAsUser: 10001
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities: {drop: [ALL]}
      volumes:
        - name: runs
          persistentVolumeClaim: {claimName: gtos-runs}
        - name: cache
          emptyDir: {}
