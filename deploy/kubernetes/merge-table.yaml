# Merge the shards of deploy/kubernetes/build-table.yaml (see there), once
# job/omnisynth-shards is complete.
apiVersion: batch/v1
kind: Job
metadata:
  name: omnisynth-merge
spec:
  backoffLimit: 2
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: merge
          image: omnisynth:latest
          command: ["/bin/sh", "/deploy/merge.sh"]
          env:
            - name: SHARDS
              value: "16"
            - name: OUT_DIR
              value: /data/omnisynth
          volumeMounts:
            - { name: deploy, mountPath: /deploy }
            - { name: data, mountPath: /data }
      volumes:
        - name: deploy
          configMap: { name: omnisynth-deploy }
        - name: data
          persistentVolumeClaim: { claimName: omnisynth-data }
