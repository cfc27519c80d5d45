# The shared volume the shards write to and the merge reads: ReadWriteMany, so that pods on
# several nodes mount it at once (NFS, CephFS, a cloud file store…). See docs/cluster.md.
apiVersion: v1
kind: PersistentVolumeClaim
metadata:
  name: arena-results
spec:
  accessModes: ["ReadWriteMany"]
  resources:
    requests:
      storage: 10Gi
